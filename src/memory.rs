//! What the machine has: memory a job needs is checked against the available memory before it
//! is allocated, so a job too large is refused with its estimate (an allocation failure would
//! abort the process instead of reporting an error).

/// Available memory in bytes (`MemAvailable` of `/proc/meminfo`), where the system says.
pub fn available_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// The available memory when `need` bytes exceed it; `None` when they fit or the machine
/// does not say.
pub fn shortfall(need: f64) -> Option<f64> {
    available_bytes().filter(|&available| need > available)
}

/// Bytes in GiB with three decimals, e.g. `7.629 GiB`.
pub fn gib(bytes: f64) -> String {
    format!("{:.3} GiB", bytes / (1024.0 * 1024.0 * 1024.0))
}
