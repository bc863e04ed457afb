//! The replay page in a real browser: headless Chromium opens view.html, the page's
//! probe presses play and seeks with the slider, and the markers' positions it reads are checked
//! against trajectory.csv. Skipped, with a message, where no Chromium is installed
//! (`CHAUFFEUR_CHROMIUM` names one; scripts/test installs Debian's `chromium` when it can).

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHAUFFEUR_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["chromium", "chromium-browser", "google-chrome"].iter().find_map(|name| {
        let out = Command::new("which").arg(name).output().ok()?;
        out.status.success().then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
    })
}

fn headless(browser: &Path, args: &[&str]) -> String {
    let mut cmd = Command::new(browser);
    cmd.args(["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-extensions"]).args(args);
    let out = cmd.output().expect("chromium runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `chauffeur run` of a scenario file's text in `dir`; the run folder.
fn run(dir: &Path, scenario: &str) -> PathBuf {
    let file = dir.join("s.toml");
    std::fs::write(&file, scenario).unwrap();
    let out = dir.join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_chauffeur"))
        .args(["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn rows(csv_path: &Path) -> Vec<[f64; 5]> {
    let mut r = csv::Reader::from_path(csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (t, px, py, ex, ey) = (col("t"), col("px"), col("py"), col("ex"), col("ey"));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let f = |i: usize| rec[i].parse::<f64>().unwrap();
            [f(t), f(px), f(py), f(ex), f(ey)]
        })
        .collect()
}

#[test]
fn the_replay_plays_moves_the_markers_along_the_recorded_path_and_seeks() {
    let Some(browser) = chromium() else {
        eprintln!("skipped: no Chromium found (install Debian's `chromium`, or set CHAUFFEUR_CHROMIUM)");
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"stage3\"\n[pursuer]\nkind = \"near-optimal\"\n[evader]\npolicy = \"optimal\"\n[solver]\nnodes = 201\n",
    );
    let page = out.join("view.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing to fetch, and the policy forbids fetching anyway.
    assert!(html.contains("default-src 'none'"), "the page has its Content-Security-Policy");
    for external in ["http://", "https://", "src=", "<link", "url("] {
        assert!(!html.contains(external), "the page references something outside it: {external}");
    }
    assert!(html.len() < 2 << 20, "a 10-s run's page is under 2 MB: {} bytes", html.len());

    let url = format!("file://{}#probe", page.display());
    let dom = headless(&browser, &["--virtual-time-budget=4000", "--dump-dom", &url]);
    let start = dom.find("<pre id=\"probe\">").expect("the page ran its probe") + "<pre id=\"probe\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let probe: serde_json::Value = serde_json::from_str(&dom[start..end]).expect("the probe wrote its readings");

    let recorded = rows(&out.join("trajectory.csv"));
    let check = |reading: &serde_json::Value, what: &str| -> f64 {
        let r = &reading[0]; // the run (the Stage 1 counterpart is the second)
        let t = r["t"].as_f64().unwrap();
        let k = r["k"].as_u64().unwrap() as usize;
        let row = recorded[k];
        // The marker is the row in force at t: t_k ≤ t < t_{k+1}.
        assert!(row[0] <= t + 1e-9, "{what}: row {k} at {} after t = {t}", row[0]);
        if let Some(next) = recorded.get(k + 1) {
            assert!(t < next[0] + 1e-9, "{what}: t = {t} past row {}", k + 1);
        }
        // Positions as recorded (the page rounds to the micrometre).
        let p = [r["pursuer"][0].as_f64().unwrap(), r["pursuer"][1].as_f64().unwrap()];
        let e = [r["evader"][0].as_f64().unwrap(), r["evader"][1].as_f64().unwrap()];
        for (got, want) in [(p[0], row[1]), (p[1], row[2]), (e[0], row[3]), (e[1], row[4])] {
            assert!((got - want).abs() <= 1e-6, "{what}: marker at {got}, trajectory.csv {want}");
        }
        t
    };
    let t0 = check(&probe["loaded"], "loaded");
    let t1 = check(&probe["played"], "after a second of play");
    let t2 = check(&probe["seeked"], "after seeking");
    assert_eq!(t0, 0.0);
    // Play advanced the time by about the second the probe waited (virtual time), at speed 1.
    assert!((0.9..1.5).contains(&t1), "played to t = {t1}");
    // The slider at 40 % of its range puts the time at 40 % of the longest run (two runs on the
    // page: this one and its Stage 1 counterpart, which lasts longer).
    let page_end = probe["T"].as_f64().unwrap();
    assert_eq!(probe["seeked"].as_array().unwrap().len(), 2);
    assert!(page_end >= recorded.last().unwrap()[0], "the page spans the run: {page_end}");
    assert!((t2 - 0.4 * page_end).abs() < 1e-9, "seeked to t = {t2}, not 0.4 × {page_end}");
    // The markers moved along the path: the pursuer is elsewhere after playing and after seeking.
    let pos = |r: &serde_json::Value| (r[0]["pursuer"][0].as_f64().unwrap(), r[0]["pursuer"][1].as_f64().unwrap());
    assert!(pos(&probe["played"]) != pos(&probe["loaded"]) && pos(&probe["seeked"]) != pos(&probe["played"]));

    // A screenshot for the record.
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("view.png");
    headless(
        &browser,
        &[
            "--window-size=1000,1150",
            &format!("--screenshot={}", shot.display()),
            &format!("file://{}", page.display()),
        ],
    );
    let png = std::fs::read(&shot).expect("a screenshot was written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    eprintln!("screenshot: {}", shot.display());
}

#[test]
fn a_hostile_scenario_name_shows_as_text_and_runs_no_code_in_the_browser() {
    let Some(browser) = chromium() else {
        eprintln!("skipped: no Chromium found (install Debian's `chromium`, or set CHAUFFEUR_CHROMIUM)");
        return;
    };
    // Each string would run code if it reached the page as markup: an inline handler, a script
    // element after closing the data block, a comment that swallows the page's own script.
    let hostile = r#"<img src=x onerror="document.body.dataset.injected='img'"></script><script>document.body.dataset.injected='script'</script><!--<script>"#;
    let tmp = tempfile::tempdir().unwrap();
    let name = serde_json::to_string(hostile).unwrap();
    let out = run(
        tmp.path(),
        &format!(
            "name = {name}\ndescription = {name}\n[pursuer]\nkind = \"classical\"\n[evader]\npolicy = \"optimal\"\n[solver]\nnodes = 201\n[game]\ntime_limit = 2.0\n"
        ),
    );
    let page = out.join("view.html");
    let url = format!("file://{}#probe", page.display());
    let dom = headless(&browser, &["--virtual-time-budget=3000", "--dump-dom", &url]);
    // The page's own script ran (its probe wrote its readings) ...
    let start = dom.find("<pre id=\"probe\">").expect("the page has its probe") + "<pre id=\"probe\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let probe: serde_json::Value = serde_json::from_str(&dom[start..end]).expect("the page's own script ran");
    assert!(probe["T"].as_f64().unwrap() > 0.0);
    // ... and no injected code did: no element of the name's, no side effect on the body.
    assert!(!dom.contains("data-injected"), "injected code ran: {dom}");
    assert!(!dom.contains("<img"), "the name became an element");
    // The name is on the page as text: in the title, the heading and the legend.
    let shown = hostile.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    assert!(dom.matches(&shown).count() >= 3, "the name is shown as text in the title, heading and legend: {dom}");
}
