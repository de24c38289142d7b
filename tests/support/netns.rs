//! Two network namespaces joined by a veth pair, made by a test and removed
//! when it drops (even on a panic): host A at `10.<x>.<y>.1`, host B at
//! `…2`, nothing else reachable. Needs root (`ip netns`).

use std::process::{Command, Output, Stdio};

/// The two namespaces of one test.
pub struct TwoHosts {
    /// Namespace of host A (the plant's).
    pub a: String,
    /// Namespace of host B (the controller's).
    pub b: String,
    /// A's veth end, inside A.
    pub veth_a: String,
    /// A's address.
    pub addr_a: String,
    /// B's address.
    pub addr_b: String,
}

fn ip(args: &[&str]) -> Result<Output, String> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(out)
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

impl TwoHosts {
    /// Creates both namespaces, the veth pair and the addresses; `tag`
    /// (1–250) keeps the names and subnets of different tests apart. Err
    /// says why namespaces are not available here.
    pub fn create(tag: u8) -> Result<TwoHosts, String> {
        let pid = std::process::id() % 10_000;
        let hosts = TwoHosts {
            a: format!("mh{pid}a{tag}"),
            b: format!("mh{pid}b{tag}"),
            veth_a: format!("mhva{tag}"),
            addr_a: format!("10.{}.{tag}.1", 100 + pid % 100),
            addr_b: format!("10.{}.{tag}.2", 100 + pid % 100),
        };
        let veth_b = format!("mhvb{tag}");
        // Leftovers of a killed earlier run with the same names.
        let _ = ip(&["netns", "del", &hosts.a]);
        let _ = ip(&["netns", "del", &hosts.b]);
        ip(&["netns", "add", &hosts.a])?;
        ip(&["netns", "add", &hosts.b])?;
        let (a, b) = (hosts.a.as_str(), hosts.b.as_str());
        let steps: [&[&str]; 9] = [
            &[
                "link",
                "add",
                &hosts.veth_a,
                "netns",
                a,
                "type",
                "veth",
                "peer",
                &veth_b,
                "netns",
                b,
            ],
            &[
                "-n",
                a,
                "addr",
                "add",
                &format!("{}/24", hosts.addr_a),
                "dev",
                &hosts.veth_a,
            ],
            &[
                "-n",
                b,
                "addr",
                "add",
                &format!("{}/24", hosts.addr_b),
                "dev",
                &veth_b,
            ],
            &["-n", a, "link", "set", &hosts.veth_a, "up"],
            &["-n", b, "link", "set", &veth_b, "up"],
            &["-n", a, "link", "set", "lo", "up"],
            &["-n", b, "link", "set", "lo", "up"],
            &["-n", a, "route", "show"],
            &["-n", b, "route", "show"],
        ];
        for step in steps {
            ip(step)?;
        }
        Ok(hosts)
    }

    /// `mannhil ARGS` inside namespace `ns` (through `ip netns exec`).
    pub fn mannhil(&self, ns: &str, args: &[&str]) -> Command {
        let mut cmd = Command::new("ip");
        cmd.args(["netns", "exec", ns])
            .arg(crate::mannhil())
            .args(args)
            .current_dir(crate::repo())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        cmd
    }

    /// Sets host A's link down (the cable pulled).
    pub fn pull_cable(&self) -> Result<(), String> {
        ip(&["-n", &self.a, "link", "set", &self.veth_a, "down"]).map(drop)
    }
}

impl Drop for TwoHosts {
    fn drop(&mut self) {
        // Deleting a namespace deletes the veth end inside it, and its peer.
        let _ = ip(&["netns", "del", &self.a]);
        let _ = ip(&["netns", "del", &self.b]);
    }
}

/// The namespaces, or the reason they cannot be made, printed; the caller
/// returns (the test is skipped with that reason, never silently passed).
pub fn two_hosts_or_skip(tag: u8) -> Option<TwoHosts> {
    match TwoHosts::create(tag) {
        Ok(h) => Some(h),
        Err(why) => {
            eprintln!("SKIPPED: network namespaces are not available here: {why}");
            None
        }
    }
}
