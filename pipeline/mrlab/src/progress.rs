//! Progress bars on stderr: the binary's implementation of the stage observer trait.

use std::io::IsTerminal as _;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mrlab_core::{Progress, Warning};

/// Draws an indicatif bar per unit of work; hidden when stderr is not a terminal or with
/// `--quiet`. Bars appear only for work that lasts longer than about a second.
pub struct Bars {
    visible: bool,
    bar: Option<ProgressBar>,
    quiet: bool,
    pub warnings: Vec<Warning>,
}

impl Bars {
    pub fn new(quiet: bool) -> Self {
        Self { visible: !quiet && std::io::stderr().is_terminal(), bar: None, quiet, warnings: Vec::new() }
    }
}

impl Progress for Bars {
    fn start(&mut self, label: &str, total: Option<u64>) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        let bar = match total {
            Some(n) => ProgressBar::with_draw_target(Some(n), ProgressDrawTarget::hidden()),
            None => ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden()),
        };
        if self.visible {
            let style = ProgressStyle::with_template("{spinner} {msg:<24} [{elapsed_precise}] {wide_bar} {pos}/{len}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar.set_message(label.to_owned());
            // show only after a second: short work never flashes a bar
            let b2 = bar.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(1000));
                if !b2.is_finished() {
                    b2.set_draw_target(ProgressDrawTarget::stderr());
                    b2.enable_steady_tick(Duration::from_millis(120));
                }
            });
        }
        self.bar = Some(bar);
    }

    fn advance(&mut self, delta: u64) {
        if let Some(b) = &self.bar {
            b.inc(delta);
        }
    }

    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }

    fn warn(&mut self, warning: Warning) {
        if !self.quiet {
            eprintln!("warning: [{}] {}", warning.stage, warning.message);
        }
        self.warnings.push(warning);
    }
}

/// Iterations of a fitter or optimiser advance the current bar by one (the algorithms emit
/// [`mrlab_core::IterState`]; the bar is one of their observers).
impl mrlab_core::Observe for Bars {
    fn observe(&mut self, _state: &mrlab_core::IterState<'_>) {
        self.advance(1);
    }
}
