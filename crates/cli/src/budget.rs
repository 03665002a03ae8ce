//! How much memory a run may take: the machine's free memory, and the process's own limits.
//!
//! A run checks what it will hold against this before it allocates anything large, so that a
//! request too large for the machine is an input error with the size it needed (status 2), not an
//! allocation abort or a driver's crash half-way.

use std::path::Path;

/// Bytes this process may still allocate: the least of the memory the machine has free
/// (`MemAvailable`), what its address-space limit leaves (`RLIMIT_AS` less what it has mapped),
/// and what its cgroup leaves (`memory.max` less `memory.current`). 4 GiB where none can be read.
pub fn available() -> u64 {
    let mut budget = u64::MAX;
    if let Some(free) = meminfo("MemAvailable:") {
        budget = budget.min(free);
    }
    if let Some(limit) = address_space_limit() {
        let mapped = status_kib("VmSize:").unwrap_or(0);
        budget = budget.min(limit.saturating_sub(mapped));
    }
    if let Some(left) = cgroup_left() {
        budget = budget.min(left);
    }
    if budget == u64::MAX { 4 << 30 } else { budget }
}

/// What this process's address-space limit (`RLIMIT_AS`, `ulimit -v`) leaves it: the limit and
/// what is left of it (less what it has mapped), `None` where there is no limit.
pub fn address_space() -> Option<(u64, u64)> {
    let limit = address_space_limit()?;
    let mapped = status_kib("VmSize:").unwrap_or(0);
    Some((limit, limit.saturating_sub(mapped)))
}

/// A `key: N kB` line of `/proc/meminfo`, in bytes.
fn meminfo(key: &str) -> Option<u64> {
    kib_line(&std::fs::read_to_string("/proc/meminfo").ok()?, key)
}

/// A `key: N kB` line of `/proc/self/status`, in bytes.
fn status_kib(key: &str) -> Option<u64> {
    kib_line(&std::fs::read_to_string("/proc/self/status").ok()?, key)
}

fn kib_line(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()?
        .checked_mul(1024)
}

/// The soft `RLIMIT_AS` from `/proc/self/limits` ("Max address space"), `None` where unlimited.
fn address_space_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// What this process's cgroup (v2) may still take, `None` where it has no limit.
fn cgroup_left() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let rel = text.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = Path::new("/sys/fs/cgroup").join(rel.trim_start_matches('/'));
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?;
    let current: u64 = read("memory.current")?.trim().parse().unwrap_or(0);
    Some(max.saturating_sub(current))
}

/// `12.3 GB`-style sizes for messages.
pub fn human_bytes(b: u128) -> String {
    let units = ["bytes", "KB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = b as f64;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} bytes")
    } else {
        format!("{x:.1} {}", units[u])
    }
}

/// Refuses `bytes` of memory for `what` where the budget does not hold them: an input error that
/// says what was asked and what there is.
pub fn check(bytes: u128, what: &str) -> Result<(), crate::Failure> {
    let budget = available() as u128;
    if bytes > budget {
        return Err(crate::Failure::Input(format!(
            "{what} needs about {} of memory, more than the {} this process may take",
            human_bytes(bytes),
            human_bytes(budget)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_this_machine() {
        // Whatever the machine, the budget is positive and no more than its free memory.
        let b = super::available();
        assert!(b > 0);
        if let Some(free) = super::meminfo("MemAvailable:") {
            assert!(b <= free);
        }
        assert_eq!(
            super::kib_line("MemAvailable:   12 kB\n", "MemAvailable:"),
            Some(12 * 1024)
        );
    }
}
