//! The HTML reports in a real headless browser (Chromium): each page loads with no console
//! message (the page's content security policy forbids scripts and outside files, so any
//! would log one), and every figure renders as SVG with a non-empty drawing. Chromium is
//! installed by `.ci/run`; outside CI the test is skipped when no browser is found.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser: `TRIAX_BROWSER`, else the first of the usual Chromium names on the path.
fn browser() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("TRIAX_BROWSER") {
        return Some(path.into());
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// Loads `page` headless: the DOM after the load, and the browser's console lines.
fn load(browser: &Path, page: &Path) -> (String, Vec<String>) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            "--dump-dom",
        ])
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("the browser starts");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// A script that measures every inline SVG figure and writes the result into the DOM:
/// `figures=N rendered=M` where rendered figures are SVG elements with a drawing of
/// non-zero size.
const CHECK: &str = "<script>\
const figures = [...document.querySelectorAll('figure > svg')];\
const rendered = figures.filter(s => s instanceof SVGSVGElement && s.getBBox().width > 0 \
  && s.getBBox().height > 0 && s.getBoundingClientRect().width > 0 && s.querySelectorAll('*').length > 10);\
document.body.setAttribute('data-check', 'figures=' + figures.length + ' rendered=' + rendered.length);\
</script>";

/// Checks one report page: no console message as shipped, and every one of `figures`
/// figures rendered (measured on a copy that allows the checking script).
fn check_page(browser: &Path, page: &Path, figures: usize) {
    let (_, console) = load(browser, page);
    assert!(console.is_empty(), "{}: {console:#?}", page.display());
    let html = std::fs::read_to_string(page).unwrap();
    let checked = html
        .replace(
            "default-src 'none'",
            "default-src 'none'; script-src 'unsafe-inline'",
        )
        .replace("</body>", &format!("{CHECK}</body>"));
    let copy = page.with_file_name("checked.html");
    std::fs::write(&copy, checked).unwrap();
    let (dom, console) = load(browser, &copy);
    assert!(console.is_empty(), "{}: {console:#?}", copy.display());
    let want = format!("data-check=\"figures={figures} rendered={figures}\"");
    assert!(
        dom.contains(&want),
        "{}: {}",
        page.display(),
        dom.lines()
            .find(|l| l.contains("data-check"))
            .unwrap_or("no data-check: the script did not run")
    );
}

fn triax(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_triax"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the triax binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn html_reports_load_and_render_every_figure_in_a_headless_browser() {
    let Some(browser) = browser() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must run the browser test, but no Chromium was found (set TRIAX_BROWSER)"
        );
        eprintln!("skipped: no Chromium on the path (set TRIAX_BROWSER)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("triax-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let analyze = dir.join("analyze");
    triax(&[
        "analyze",
        "lab_data/hydrostone",
        "--units",
        "psi",
        "--report",
        analyze.to_str().unwrap(),
    ]);
    check_page(&browser, &analyze.join("report.html"), 4);
    let calibrate = dir.join("calibrate");
    triax(&[
        "calibrate",
        "calibrations/hydrostone.toml",
        "--model",
        "surrogate",
        "--out",
        calibrate.to_str().unwrap(),
    ]);
    check_page(&browser, &calibrate.join("report.html"), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}
