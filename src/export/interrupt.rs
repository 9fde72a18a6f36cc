//! Ctrl-C, SIGTERM and SIGHUP: a run that is stopped removes its own temporary files
//! and releases its folder locks, and is never stopped half-way through a commit.
//!
//! Every temporary file is registered here while it exists ([`register_temp`]), and
//! every commit runs inside [`commit_section`]. When the signal handler (installed by
//! [`install`], which the `domegen` command calls first) receives a signal, it waits for
//! the commits in progress to finish, removes the registered temporary files, runs the
//! registered lock releases, and exits with 128 + the signal number (130 for SIGINT,
//! 143 for SIGTERM, 129 for SIGHUP). Outputs already committed stay; nothing is left
//! half-replaced.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, RwLock, RwLockReadGuard};

/// Held shared by every commit, exclusively by the signal handler.
static COMMITS: RwLock<()> = RwLock::new(());

#[derive(Default)]
struct Registry {
    next: u64,
    temps: HashMap<u64, PathBuf>,
    releases: HashMap<u64, Box<dyn Fn() + Send>>,
}

static REGISTRY: Mutex<Option<Registry>> = Mutex::new(None);

fn registry() -> MutexGuard<'static, Option<Registry>> {
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// A registration; dropping it unregisters.
#[derive(Debug)]
pub struct Registered(u64);

impl Drop for Registered {
    fn drop(&mut self) {
        if let Some(r) = registry().as_mut() {
            r.temps.remove(&self.0);
            r.releases.remove(&self.0);
        }
    }
}

/// Creates a temporary file with `create` (which returns it and its path) while no
/// signal can be handled in between, and registers its path for removal on a signal.
pub fn register_temp<T>(
    create: impl FnOnce() -> std::io::Result<(T, PathBuf)>,
) -> std::io::Result<(T, Registered)> {
    let mut guard = registry();
    let r = guard.get_or_insert_with(Registry::default);
    let (made, path) = create()?;
    r.next += 1;
    let id = r.next;
    r.temps.insert(id, path);
    Ok((made, Registered(id)))
}

/// Registers `release`, run when a signal stops the process (a folder lock's release).
pub fn register_release(release: Box<dyn Fn() + Send>) -> Registered {
    let mut guard = registry();
    let r = guard.get_or_insert_with(Registry::default);
    r.next += 1;
    let id = r.next;
    r.releases.insert(id, release);
    Registered(id)
}

/// Held across a commit: a signal that arrives meanwhile is handled after it.
pub fn commit_section() -> RwLockReadGuard<'static, ()> {
    COMMITS.read().unwrap_or_else(|e| e.into_inner())
}

/// Installs the handler for SIGINT, SIGTERM and SIGHUP (see the module docs).
#[cfg(unix)]
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("domegen-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let _no_commit = COMMITS.write().unwrap_or_else(|e| e.into_inner());
                let mut guard = registry();
                if let Some(r) = guard.as_mut() {
                    for p in r.temps.values() {
                        let _ = std::fs::remove_file(p);
                    }
                    for release in r.releases.values() {
                        release();
                    }
                }
                let name = match sig {
                    SIGINT => "SIGINT",
                    SIGTERM => "SIGTERM",
                    _ => "SIGHUP",
                };
                eprintln!(
                    "domegen: stopped by {name}; its temporary files and locks are removed, and outputs it had already committed stay"
                );
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}

/// Installs nothing where signals are not Unix signals.
#[cfg(not(unix))]
pub fn install() -> std::io::Result<()> {
    Ok(())
}
