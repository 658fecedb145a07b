//! The lock of a records file: one writer per file, also across the nodes of a cluster that share
//! the records folder.
//!
//! A lock file names its holder by host, process id, boot id and the process's start time
//! ([`Holder`]). Whether a holder still runs can only be told on its own host: there a holder whose
//! process is gone, whose boot id is another boot's, or whose process id now belongs to a process
//! started at another time, is stale and its lock is taken over. A holder on another host is never
//! judged: the lock is refused with the holder named, and `cargo xtask records unlock DIR` breaks
//! it on purpose ([`crate::store::unlock`]).
//!
//! The lock file is written whole before it appears (a temporary file hard-linked into place, the
//! link failing if the lock exists), so a reader never sees a half-written holder; hard links are
//! atomic on NFS too.

use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{ExperimentError, Result};

/// Who holds a lock.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Holder {
    /// The holder's host name (`/proc/sys/kernel/hostname`).
    pub host: String,
    /// Its process id on that host.
    pub pid: u32,
    /// The boot id of that host when the lock was taken (`/proc/sys/kernel/random/boot_id`).
    #[serde(default)]
    pub boot_id: Option<String>,
    /// The process's start time in clock ticks after boot (`/proc/PID/stat`, field 22): a pid
    /// reused by a later process has another.
    #[serde(default)]
    pub start_ticks: Option<u64>,
}

impl fmt::Display for Holder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "process {} on host {}", self.pid, self.host)
    }
}

/// What a lock file's holder is, as judged from this host.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Judgement {
    /// Running on this host: the lock stands.
    Alive,
    /// Gone (or another boot's, or its pid reused): the lock may be taken over.
    Stale,
    /// On another host: not judged from here.
    Elsewhere,
}

/// The first line of a file under `/proc`, trimmed, if readable.
fn proc_line(path: &str) -> Option<String> {
    fs::read_to_string(path)
        .ok()
        .map(|text| text.lines().next().unwrap_or("").trim().to_string())
        .filter(|line| !line.is_empty())
}

/// This host's name.
pub fn host_name() -> String {
    proc_line("/proc/sys/kernel/hostname")
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|h| !h.is_empty()))
        .unwrap_or_else(|| "localhost".to_string())
}

/// The start time of process `pid` in clock ticks after boot, if it runs on this host.
fn start_ticks(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count from after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

impl Holder {
    /// This process.
    pub fn me() -> Holder {
        let pid = std::process::id();
        Holder {
            host: host_name(),
            pid,
            boot_id: proc_line("/proc/sys/kernel/random/boot_id"),
            start_ticks: start_ticks(pid),
        }
    }

    /// Reads a lock file's holder. A bare process id is the lock of an earlier rerl, which wrote
    /// no host: it is taken to be this host's.
    pub fn parse(text: &str) -> Option<Holder> {
        let text = text.trim();
        if let Ok(pid) = text.parse::<u32>() {
            return Some(Holder {
                host: host_name(),
                pid,
                boot_id: None,
                start_ticks: None,
            });
        }
        serde_json::from_str(text).ok()
    }

    /// Whether this holder still runs, judged from this host.
    pub fn judge(&self) -> Judgement {
        let me = Holder::me();
        if self.host != me.host {
            return Judgement::Elsewhere;
        }
        if let (Some(theirs), Some(ours)) = (&self.boot_id, &me.boot_id) {
            if theirs != ours {
                return Judgement::Stale;
            }
        }
        match (start_ticks(self.pid), self.start_ticks) {
            (None, _) if !Path::new("/proc").join(self.pid.to_string()).exists() => Judgement::Stale,
            (Some(now), Some(then)) if now != then => Judgement::Stale,
            _ => Judgement::Alive,
        }
    }
}

/// A held lock; the file is removed when dropped.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

/// The lock file of `file` (`FILE.lock`).
pub fn lock_path(file: &Path) -> PathBuf {
    let mut name = file.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

impl Lock {
    /// Takes the lock of `file`: refused while a live process on this host holds it, or while
    /// any process on another host does; a stale local holder's lock is taken over.
    pub fn take(file: &Path) -> Result<Lock> {
        let path = lock_path(file);
        let me = Holder::me();
        let text = serde_json::to_string(&me)?;
        loop {
            match create_whole(&path, text.as_bytes())? {
                true => return Ok(Lock { path }),
                false => judge_existing(&path)?,
            }
        }
    }
}

/// Creates `path` holding `contents`, all at once: written and synced under a staging name
/// (`PATH.HOST.PID.N`, N counting this process's calls), then hard-linked into place, so that a
/// reader never sees it empty or half written (a plain `create_new` and write leaves a moment
/// where another process on the cluster reads an empty file). `Ok(false)` when `path` already
/// exists (left as it is).
pub(crate) fn create_whole(path: &Path, contents: &[u8]) -> Result<bool> {
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let me = Holder::me();
    let mut staging = path.as_os_str().to_owned();
    staging.push(format!(".{}.{}.{call}", me.host, me.pid));
    let staging = PathBuf::from(staging);
    let written =
        fs::File::create(&staging).and_then(|mut f| f.write_all(contents).and_then(|()| f.sync_all()));
    if let Err(e) = written {
        let _ = fs::remove_file(&staging);
        return Err(ExperimentError::io(&staging)(e));
    }
    let linked = match fs::hard_link(&staging, path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(ExperimentError::io(path)(e)),
    };
    let _ = fs::remove_file(&staging);
    linked
}

/// Decides about an existing lock file: an error when it stands, `Ok` after removing a stale one.
fn judge_existing(path: &Path) -> Result<()> {
    let text = match fs::read_to_string(path) {
        Ok(text) => text,
        // Released between our link and our read: try again.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(ExperimentError::io(path)(e)),
    };
    let Some(holder) = Holder::parse(&text) else {
        return Err(ExperimentError::LockUnreadable {
            path: path.to_path_buf(),
            text: text.chars().take(200).collect(),
        });
    };
    match holder.judge() {
        Judgement::Alive => Err(ExperimentError::Locked {
            path: path.to_path_buf(),
            holder,
        }),
        Judgement::Elsewhere => Err(ExperimentError::LockedElsewhere {
            path: path.to_path_buf(),
            holder,
        }),
        Judgement::Stale => {
            eprintln!(
                "note: {}: took over a stale lock ({holder}, no longer running)",
                path.display()
            );
            match fs::remove_file(path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(ExperimentError::io(path)(e)),
                _ => Ok(()),
            }
        }
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_named() {
        let me = Holder::me();
        assert_eq!(me.pid, std::process::id());
        assert!(me.start_ticks.is_some(), "Linux gives a start time");
        assert_eq!(me.judge(), Judgement::Alive);
        let text = serde_json::to_string(&me).unwrap();
        assert_eq!(Holder::parse(&text), Some(me));
    }

    #[test]
    fn a_reused_pid_or_another_boot_is_stale() {
        let mut reused = Holder::me();
        reused.start_ticks = reused.start_ticks.map(|t| t + 1);
        assert_eq!(reused.judge(), Judgement::Stale);
        let mut rebooted = Holder::me();
        rebooted.boot_id = Some("another-boot".into());
        assert_eq!(rebooted.judge(), Judgement::Stale);
        let mut elsewhere = Holder::me();
        elsewhere.host = format!("{}-other", elsewhere.host);
        assert_eq!(elsewhere.judge(), Judgement::Elsewhere);
    }

    #[test]
    fn a_bare_pid_is_a_local_legacy_lock() {
        let holder = Holder::parse(" 4242\n").unwrap();
        assert_eq!((holder.pid, holder.host), (4242, host_name()));
        assert_eq!(Holder::parse("not a lock"), None);
    }
}
