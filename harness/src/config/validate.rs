//! Range checks of a parsed config; every error names the key and the value.

use super::limits::{show_f64, within_time_range};
use super::{CommandKind, ConfigError, PlantModel, ScenarioConfig};

fn range(key: &str, requirement: &str, value: impl ToString) -> ConfigError {
    ConfigError::Range {
        key: key.to_string(),
        requirement: requirement.to_string(),
        value: value.to_string(),
    }
}

fn finite(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(range(key, "must be finite", show_f64(value)))
    }
}

fn non_negative(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(range(key, "must be finite and >= 0", show_f64(value)))
    }
}

fn positive(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(range(key, "must be finite and > 0", show_f64(value)))
    }
}

fn at_least_one(key: &str, value: usize) -> Result<(), ConfigError> {
    if value >= 1 {
        Ok(())
    } else {
        Err(range(key, "must be >= 1", value))
    }
}

impl ScenarioConfig {
    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_plant()?;
        self.validate_command()?;
        self.validate_controller()?;
        self.validate_run()?;
        self.validate_budget()
    }

    fn validate_plant(&self) -> Result<(), ConfigError> {
        let p = &self.plant;
        for &t in p.change_times_s.iter().flatten() {
            non_negative("plant.change_times_s", t)?;
        }
        if p.example > 4 {
            return Err(range(
                "plant.example",
                "must be 0 (none), 1, 2, 3 or 4",
                p.example,
            ));
        }
        at_least_one("plant.substeps", p.substeps)?;
        self.validate_model_keys()?;
        for (key, values) in [("plant.a", p.a.as_ref()), ("plant.b", p.b.as_ref())] {
            for v in values.into_iter().flatten().flatten() {
                finite(key, *v)?;
            }
        }
        for (key, values) in [("plant.b_r", p.b_r.as_ref()), ("plant.x0", p.x0.as_ref())] {
            for v in values.into_iter().flatten() {
                finite(key, *v)?;
            }
        }
        Ok(())
    }

    /// `a`, `b`, `b_r` as `plant.model` wants them: all three for a linear
    /// plant, none for the B747, all or none for an external plant; an FMU
    /// plant is checked by `validate_fmu`.
    fn validate_model_keys(&self) -> Result<(), ConfigError> {
        let p = &self.plant;
        let linear_keys = [
            ("plant.a", p.a.is_some()),
            ("plant.b", p.b.is_some()),
            ("plant.b_r", p.b_r.is_some()),
        ];
        match p.model {
            PlantModel::Linear => {
                for (key, present) in linear_keys {
                    if !present {
                        return Err(range(
                            key,
                            "is required with plant.model = \"linear\"",
                            "nothing",
                        ));
                    }
                }
            }
            PlantModel::B747 => {
                for (key, present) in linear_keys {
                    if present {
                        return Err(range(
                            key,
                            "is only used with plant.model = \"linear\" or \"external\"",
                            "a value",
                        ));
                    }
                }
            }
            PlantModel::Fmu => self.validate_fmu()?,
            PlantModel::External => {
                let given = linear_keys.iter().filter(|(_, present)| *present).count();
                if given != 0 && given != 3 {
                    return Err(range(
                        "plant.a",
                        "and plant.b, plant.b_r must be given together (the external plant's nominal model)",
                        format!("{given} of the 3"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `model = "fmu"`: the file and the mapping are there; `a`, `b`, `b_r`
    /// come together (they are checked against the FMU when it is opened).
    fn validate_fmu(&self) -> Result<(), ConfigError> {
        let p = &self.plant;
        if p.fmu.is_none() {
            return Err(range(
                "plant.fmu",
                "is required with plant.model = \"fmu\"",
                "nothing",
            ));
        }
        if p.mapping.is_none() {
            return Err(range(
                "plant.mapping",
                "is required with plant.model = \"fmu\" (states, inputs; see configs/README.md)",
                "nothing",
            ));
        }
        let given = [p.a.is_some(), p.b.is_some(), p.b_r.is_some()];
        if given.iter().any(|g| *g) && !given.iter().all(|g| *g) {
            return Err(range(
                "plant.a",
                "and plant.b, plant.b_r must be given together (the FMU's nominal model)",
                "some of them",
            ));
        }
        for t in p.mapping.iter().flat_map(|m| &m.change_times_s) {
            finite("plant.mapping.change_times_s", *t)?;
        }
        Ok(())
    }

    fn validate_command(&self) -> Result<(), ConfigError> {
        let c = &self.command;
        finite("command.amplitude_deg", c.amplitude_deg)?;
        finite("command.amplitude", c.amplitude.unwrap_or(0.0))?;
        non_negative("command.start_s", c.start_s)?;
        positive("command.period_s", c.period_s)?;
        positive("command.frequency_hz", c.frequency_hz)?;
        if c.kind == CommandKind::Csv && c.file.is_none() {
            return Err(range(
                "command.file",
                "is required with command.kind = \"csv\"",
                "nothing",
            ));
        }
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ConfigError> {
        let (c, options) = (&self.controller.params, &self.controller.options);
        at_least_one("controller.N", c.n_hidden)?;
        at_least_one("controller.n_s", c.n_s)?;
        for (key, value) in [
            ("controller.c_w", c.c_w),
            ("controller.w_q", c.w_q),
            ("controller.gamma_w", c.gamma_w),
            ("controller.gamma_v", c.gamma_v),
            ("controller.kappa", c.kappa),
            ("controller.k_z", c.k_z),
            ("controller.Z_m", c.z_m),
        ] {
            non_negative(key, value)?;
        }
        positive("controller.K_v", options.k_v)?;
        positive("controller.K_r", options.k_r)?;
        for (key, value) in [("controller.u_min", c.u_min), ("controller.u_max", c.u_max)] {
            if let Some(v) = value {
                finite(key, v)?;
            }
        }
        if let Some(limit) = options.u_ad_limit {
            positive("controller.u_ad_limit", limit)?;
        }
        if let (Some(lo), Some(hi)) = (c.u_min, c.u_max)
            && lo >= hi
        {
            return Err(range(
                "controller.u_min",
                &format!("must be < controller.u_max ({hi})"),
                lo,
            ));
        }
        Ok(())
    }

    fn validate_run(&self) -> Result<(), ConfigError> {
        let r = &self.run;
        if !(r.rate_hz.is_finite() && r.rate_hz > 0.0 && r.rate_hz <= 1.0e6) {
            return Err(range("run.rate_hz", "must be in (0, 1e6]", r.rate_hz));
        }
        positive("run.duration_s", r.duration_s)?;
        if self.steps() == 0 {
            return Err(range(
                "run.duration_s",
                "must last at least one period (1 / run.rate_hz)",
                r.duration_s,
            ));
        }
        if !(1..=99).contains(&r.fifo_priority) {
            return Err(range(
                "run.fifo_priority",
                "must be in 1..=99",
                r.fifo_priority,
            ));
        }
        positive("run.deadline_periods", r.deadline_periods)?;
        positive("run.budget_periods", r.budget_periods)?;
        if let Some(spin) = r.spin_us {
            non_negative("run.spin_us", spin)?;
        }
        positive("run.stall_us", r.stall_us)?;
        positive("run.startup_timeout_s", r.startup_timeout_s)?;
        positive("run.peer_timeout_ms", r.peer_timeout_ms)?;
        positive("run.record_segment_s", r.record_segment_s)?;
        if let Err((key, value, why)) = r.zenoh.check() {
            return Err(range(&format!("run.zenoh.{key}"), &why, value));
        }
        for (key, file) in r.zenoh.files() {
            if !file.is_file() {
                let why = "must name a readable file (PEM for TLS, JSON5 for config_file)";
                return Err(range(&format!("run.zenoh.{key}"), why, format!("{file:?}")));
            }
        }
        self.validate_run_times()
    }

    /// Every time key within [`super::MAX_TIME_S`] (after the range checks).
    fn validate_run_times(&self) -> Result<(), ConfigError> {
        let r = &self.run;
        let h = self.period();
        let mut times = vec![
            ("run.duration_s", r.duration_s, r.duration_s, 1.0, "s"),
            (
                "run.startup_timeout_s",
                r.startup_timeout_s,
                r.startup_timeout_s,
                1.0,
                "s",
            ),
            (
                "run.deadline_periods",
                r.deadline_periods,
                r.deadline_periods * h,
                r.rate_hz,
                "periods",
            ),
            (
                "run.budget_periods",
                r.budget_periods,
                r.budget_periods * h,
                r.rate_hz,
                "periods",
            ),
            ("run.stall_us", r.stall_us, r.stall_us * 1e-6, 1e6, "µs"),
            (
                "run.record_segment_s",
                r.record_segment_s,
                r.record_segment_s,
                1.0,
                "s",
            ),
            (
                "run.peer_timeout_ms",
                r.peer_timeout_ms,
                r.peer_timeout_ms * 1e-3,
                1e3,
                "ms",
            ),
        ];
        if let Some(spin) = r.spin_us {
            times.push(("run.spin_us", spin, spin * 1e-6, 1e6, "µs"));
        }
        for (key, value, seconds, per_second, unit) in times {
            within_time_range(key, value, seconds, per_second, unit)?;
        }
        Ok(())
    }

    fn validate_budget(&self) -> Result<(), ConfigError> {
        let b = &self.budget;
        for (key, value) in [
            ("budget.max_miss_rate", b.max_miss_rate),
            ("budget.max_unexplained_rate", b.max_unexplained_rate),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && (0.0..=1.0).contains(&v))
            {
                return Err(range(key, "must be in [0, 1]", v));
            }
        }
        for (row, limits) in &b.latency {
            for (q, value) in [("p99", limits.p99), ("p999", limits.p999)] {
                if value == Some(0) {
                    let key = format!("budget.{}", super::latency_key(row, q));
                    return Err(range(&key, "must be >= 1", 0));
                }
            }
        }
        Ok(())
    }
}
