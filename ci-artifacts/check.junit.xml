<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="mannhil check" tests="1" failures="1" errors="0">
    <testsuite name="mannhil check" tests="1" disabled="0" errors="0" failures="1">
        <testcase name="check_ex1_mann_1k" classname="mannhil.check" time="20.245">
            <failure message="max_unexplained_rate: 71.352 % &gt; 5.000 % allowed (14.27x the budget); by cause: plant_woke_late 7500, state_late 4899, compute_overrun 877, control_late 1384, no_control 1016; host stalls explain 7467 of 15676 misses; worst: tick 12281 state_late 8541 µs late (state 2260667 ns, compute 19612 ns, largest scheduling gap 4032688 ns, a host stall); compute_p999_ns: 6176767 ns &gt; 500000 ns allowed (12.35x the budget); compute p50 5051 ns, p99.9 6176767 ns (1222.9x the median), max 8368127 ns over 11505 samples; host stalls explain 7467 of 15676 misses" type="budget exceeded">max_unexplained_rate: 71.352 % &gt; 5.000 % allowed (14.27x the budget); by cause: plant_woke_late 7500, state_late 4899, compute_overrun 877, control_late 1384, no_control 1016; host stalls explain 7467 of 15676 misses; worst: tick 12281 state_late 8541 µs late (state 2260667 ns, compute 19612 ns, largest scheduling gap 4032688 ns, a host stall)
compute_p999_ns: 6176767 ns &gt; 500000 ns allowed (12.35x the budget); compute p50 5051 ns, p99.9 6176767 ns (1222.9x the median), max 8368127 ns over 11505 samples; host stalls explain 7467 of 15676 misses</failure>
            <system-out>check_ex1_mann_1k: FAIL (/work/main/ci-artifacts/check/check_ex1_mann_1k, 20.2 s)
  11505 steps, realtime clock, poll wait, 1000 Hz: 575 steps/s over 20.000 s of loop (20.24 s in all)
  ns                count       p50       p99     p99.9       max       mean
  wake_jitter       11505      4911    616447    940031    997375    78328.8
  state_one_way     11505    577535   5419007   7532543   7983103  1194227.4
  compute           11505      5051   4546559   6176767   8368127   230801.0
  mem_read          11505       190      1520      2022     23327      408.8
  forward           11505       658      7567     27119    109695     2143.6
  mem_write         11505        84       302       545      8703       98.6
  nn_grad           11505       318      1653      8003     43871      522.9
  step_total        11505      6019   4550655   6180863   8376319   232881.3
  round_trip         3711     16719    921087    988159    994303    94501.9
  plant_step        20000      3795      7143     28431   5521407     4365.3
  deadline misses 15676 (host stalls explain 7467, unexplained 8209; plant_woke_late 7500, state_late 4899, compute_overrun 877, control_late 1384, no_control 1016), longest streak 80, overruns 875, late discarded 6850
  worst miss: tick 12281 (state_late, 8541 µs late, host stall)
  misses: 15676 (reported, not gated)
  unexplained_misses: 8209 (reported, not gated)
  host_stall_misses: 7467 (reported, not gated)
  plant_woke_late_misses: 7500 (reported, not gated)
  state_late_misses: 4899 (reported, not gated)
  compute_overrun_misses: 877 (reported, not gated)
  control_late_misses: 1384 (reported, not gated)
  no_control_misses: 1016 (reported, not gated)
  max_miss_rate: 136.254 % (reported, not gated)
  max_unexplained_rate: 71.352 % &gt; 5.000 % allowed (14.27x the budget); by cause: plant_woke_late 7500, state_late 4899, compute_overrun 877, control_late 1384, no_control 1016; host stalls explain 7467 of 15676 misses; worst: tick 12281 state_late 8541 µs late (state 2260667 ns, compute 19612 ns, largest scheduling gap 4032688 ns, a host stall)
  max_streak: 80 (reported, not gated)
  overruns: 875 (reported, not gated)
  wake_jitter_p99_ns: 616447 ns (reported, not gated)
  wake_jitter_p999_ns: 940031 ns (reported, not gated)
  state_one_way_p99_ns: 5419007 ns (reported, not gated)
  state_one_way_p999_ns: 7532543 ns (reported, not gated)
  compute_p99_ns: 4546559 ns (reported, not gated)
  compute_p999_ns: 6176767 ns &gt; 500000 ns allowed (12.35x the budget); compute p50 5051 ns, p99.9 6176767 ns (1222.9x the median), max 8368127 ns over 11505 samples; host stalls explain 7467 of 15676 misses
  mem_read_p99_ns: 1520 ns (reported, not gated)
  mem_read_p999_ns: 2022 ns (reported, not gated)
  forward_p99_ns: 7567 ns (reported, not gated)
  forward_p999_ns: 27119 ns (reported, not gated)
  mem_write_p99_ns: 302 ns (reported, not gated)
  mem_write_p999_ns: 545 ns (reported, not gated)
  nn_grad_p99_ns: 1653 ns (reported, not gated)
  nn_grad_p999_ns: 8003 ns (reported, not gated)
  step_total_p99_ns: 4550655 ns (reported, not gated)
  step_total_p999_ns: 6180863 ns (reported, not gated)
  round_trip_p99_ns: 921087 ns (reported, not gated)
  round_trip_p999_ns: 988159 ns (reported, not gated)
  plant_step_p99_ns: 7143 ns (reported, not gated)
  plant_step_p999_ns: 28431 ns (reported, not gated)
  over budget: max_unexplained_rate: 71.352 % &gt; 5.000 % allowed (14.27x the budget); by cause: plant_woke_late 7500, state_late 4899, compute_overrun 877, control_late 1384, no_control 1016; host stalls explain 7467 of 15676 misses; worst: tick 12281 state_late 8541 µs late (state 2260667 ns, compute 19612 ns, largest scheduling gap 4032688 ns, a host stall)
  over budget: compute_p999_ns: 6176767 ns &gt; 500000 ns allowed (12.35x the budget); compute p50 5051 ns, p99.9 6176767 ns (1222.9x the median), max 8368127 ns over 11505 samples; host stalls explain 7467 of 15676 misses
</system-out>
        </testcase>
    </testsuite>
</testsuites>
