//! Text for the terminal: a user's string (a scenario's name, a path, a value quoted in an
//! error) is printed with its control characters escaped, so that it cannot move the cursor,
//! clear the screen, set the window title or reorder the line (ESC sequences, C1 controls,
//! bidirectional overrides and isolates, line breaks).

/// `s` with every control character as `\u{…}`: C0 (line breaks and tabs too: a message is one
/// line), DEL, C1, and the bidirectional embeddings, overrides and isolates (U+202A–U+202E,
/// U+2066–U+2069) and marks (U+200E, U+200F, U+061C).
pub fn shown(s: impl std::fmt::Display) -> String {
    let s = s.to_string();
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        let bidi =
            matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{200e}' | '\u{200f}' | '\u{061c}');
        if c.is_control() || bidi {
            out.push_str(&c.escape_unicode().to_string());
        } else {
            out.push(c);
        }
    }
    out
}

/// A Richardson estimate's extrapolation as the terminal shows it: `extrapolated X ± E s`, or why
/// there is none (the grids outside the asymptotic range).
pub fn extrapolation(e: &chauffeur::game::richardson::RichardsonEstimate) -> String {
    match e.extrapolation() {
        Some((x, err)) => format!("extrapolated {x:.4} ± {err:.4} s"),
        None => format!("no extrapolation: {}", e.verdict.describe()),
    }
}

/// A progress bar on standard error for a game's solve (hidden when standard error is not a
/// terminal), and the callback that moves it: steps of the tube against its budget, the front's
/// time and the nodes not reached yet.
pub fn solve_bar(label: &str) -> (indicatif::ProgressBar, impl FnMut(&chauffeur::game::Progress)) {
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} {bar:30} step {pos}/{len} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_prefix(label.to_string());
    let shown = bar.clone();
    let update = move |p: &chauffeur::game::Progress| {
        if shown.length() != Some(p.max_steps as u64) {
            shown.set_length(p.max_steps as u64);
        }
        shown.set_position(p.steps as u64);
        shown.set_message(format!("front at {:.2} s, {} of {} nodes unreached", p.time, p.unreached, p.nodes));
    };
    (bar, update)
}

/// The bar of `reproduce`'s parts (hidden with `quiet` or when standard error is not a
/// terminal).
pub fn pace_bar(quiet: bool) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    if quiet {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "[2/3] {prefix:14} {bar:30} {pos}/{len} {msg} ({elapsed}, about {eta} left)",
    ) {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    bar
}

/// Shows a step of the reproduction on its bar: the part, its items done, and the game being
/// solved.
pub fn show_pace(bar: &indicatif::ProgressBar, p: &chauffeur::paper::Pace) {
    bar.set_prefix(p.part);
    bar.set_length(p.total as u64);
    bar.set_position(p.done as u64);
    match p.solve {
        Some(s) => bar.set_message(format!(
            "solving: step {}, front at {:.2} s, {} of {} nodes unreached",
            s.steps, s.time, s.unreached, s.nodes
        )),
        None => bar.set_message(""),
    }
}

#[cfg(test)]
mod tests {
    use super::shown;

    #[test]
    fn control_sequences_and_overrides_are_escaped_and_text_is_kept() {
        assert_eq!(shown("\u{1b}[2Jname\u{7}"), "\\u{1b}[2Jname\\u{7}");
        assert_eq!(shown("a\u{202e}b\nc\u{9b}"), "a\\u{202e}b\\u{a}c\\u{9b}");
        assert_eq!(shown("μ = 0.3 — Stage 3 (ü)"), "μ = 0.3 — Stage 3 (ü)");
    }
}
