//! SIGINT, SIGTERM and SIGHUP end the run cleanly: the outputs being
//! written are dropped (their temporary files removed,
//! [`softskin_files::remove_temp_files`]), every destination is left as it
//! was, and the exit status is the conventional 128 + the signal.

/// Starts the thread that waits for the signals. Without it (a platform
/// without Unix signals, or a failure to register) an interrupted run
/// leaves its temporary file, which the next run beside it sweeps.
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            crate::out::warn(
                "could not register signal handlers: an interrupted run may leave a temporary file",
            );
            return;
        };
        let spawned = std::thread::Builder::new()
            .name("softskin-signals".into())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    let removed = softskin_files::remove_temp_files();
                    let what = if removed > 0 {
                        "; the output being written was dropped, nothing else was changed"
                    } else {
                        ""
                    };
                    crate::out::error(&format!("interrupted (signal {sig}){what}"));
                    std::process::exit(128 + sig);
                }
            });
        if spawned.is_err() {
            crate::out::warn(
                "could not start the signal thread: an interrupted run may leave a temporary file",
            );
        }
    }
}
