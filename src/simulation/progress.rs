//! The step counter a run shows on a terminal. With the `tools` feature (default)
//! it is an `indicatif` progress bar; without it, the core library has no terminal
//! output and the counter does nothing.

/// A progress bar over the steps of a run, hidden unless asked for.
pub(crate) struct StepProgress {
    #[cfg(feature = "tools")]
    bar: indicatif::ProgressBar,
}

impl StepProgress {
    /// A bar over `steps` steps, drawn only when `show`.
    pub(crate) fn new(steps: usize, show: bool) -> Self {
        #[cfg(feature = "tools")]
        {
            let bar = if show {
                indicatif::ProgressBar::new(steps as u64)
            } else {
                indicatif::ProgressBar::hidden()
            };
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} step {pos}/{len} [{bar:40}] {per_sec} eta {eta}",
                )
                .expect("template")
                .progress_chars("=> "),
            );
            StepProgress { bar }
        }
        #[cfg(not(feature = "tools"))]
        {
            let _ = (steps, show);
            StepProgress {}
        }
    }

    /// One step done.
    pub(crate) fn inc(&self) {
        #[cfg(feature = "tools")]
        self.bar.inc(1);
    }

    /// The run is over: the bar leaves the terminal.
    pub(crate) fn finish(&self) {
        #[cfg(feature = "tools")]
        self.bar.finish_and_clear();
    }
}
