//! Reports: the index renders in headless Chromium without errors and without any network
//! request, and contains the scoreboard over every published claim.

use std::io::Read as _;
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

use mrlab_e2e::{TempDir, mrlab, repo_root};

fn chromium() -> Option<PathBuf> {
    let candidates = [std::env::var("CHROMIUM").unwrap_or_default(), "/usr/bin/chromium".into(), "/usr/bin/chromium-browser".into(), "/usr/bin/google-chrome".into()];
    candidates.into_iter().filter(|c| !c.is_empty()).map(PathBuf::from).find(|p| p.exists())
}

#[test]
fn index_scoreboard_lists_every_claim() {
    let t = TempDir::new("index");
    let o = mrlab(&["report", "index", "--out", t.path().to_str().unwrap(), "--work", t.path().join("work").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(t.path().join("index.html")).unwrap();
    let claims = std::fs::read_to_string(repo_root().join("datasets/thesis/published_claims.csv")).unwrap();
    let ids: Vec<&str> = claims.lines().skip(1).filter_map(|l| l.split(',').next()).filter(|s| !s.is_empty()).collect();
    assert_eq!(ids.len(), 45);
    for id in &ids {
        assert!(html.contains(&format!("<td>{id}</td>")), "scoreboard row for {id}");
    }
    assert!(!html.contains("http://") && !html.contains("https://"), "no absolute URLs in the page");
}

#[test]
fn index_renders_in_headless_chromium_without_network() {
    let Some(browser) = chromium() else {
        assert!(std::env::var("MRLAB_REQUIRE_BROWSER").is_err(), "MRLAB_REQUIRE_BROWSER is set but no Chromium was found");
        eprintln!("SKIP index_renders_in_headless_chromium_without_network: no chromium (install Debian's chromium; .ci/run does)");
        return;
    };
    let t = TempDir::new("chromium");
    let o = mrlab(&["report", "all", "--no-rrd", "--out", t.path().to_str().unwrap(), "--work", t.path().join("work").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for page in ["index.html", "ch4.html", "ch5.html", "ch8.html"] {
        render_without_network(&browser, t.path(), page);
    }
}

fn render_without_network(browser: &std::path::Path, dir: &std::path::Path, page: &str) {
    // every request the page makes would go through this proxy: count connections
    let proxy = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = proxy.local_addr().unwrap().port();
    proxy.set_nonblocking(true).unwrap();
    let hits: Arc<Mutex<Vec<String>>> = Arc::new(Mutex::new(Vec::new()));
    let h2 = hits.clone();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s2 = stop.clone();
    let th = std::thread::spawn(move || {
        while !s2.load(Ordering::Relaxed) {
            if let Ok((mut c, _)) = proxy.accept() {
                let _ = c.set_nonblocking(false);
                let _ = c.set_read_timeout(Some(std::time::Duration::from_secs(2)));
                let mut b = [0u8; 512];
                let n = c.read(&mut b).unwrap_or(0);
                let line = String::from_utf8_lossy(&b[..n]).lines().next().unwrap_or("").to_owned();
                h2.lock().unwrap().push(line);
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    });
    let profile = dir.join(format!("profile-{page}"));
    let shot = dir.join(format!("{page}.png"));
    let url = format!("file://{}", dir.join(page).display());
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--proxy-server=http://127.0.0.1:{port}"),
            "--proxy-bypass-list=<-loopback>",
            &format!("--user-data-dir={}", profile.display()),
            "--window-size=1280,2000",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .expect("run chromium");
    let dom = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            &format!("--proxy-server=http://127.0.0.1:{port}"),
            "--proxy-bypass-list=<-loopback>",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &url,
        ])
        .output()
        .expect("run chromium --dump-dom");
    stop.store(true, Ordering::Relaxed);
    let _ = th.join();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{page}: chromium failed: {log}");
    for bad in ["Uncaught", "Refused to", "Content Security Policy", "Failed to load resource"] {
        assert!(!log.contains(bad), "console reports '{bad}':\n{log}");
    }
    // Chromium's own service traffic (network time, component updates, account check) also goes
    // through the proxy; anything else is a request made by the page.
    const BROWSER_SERVICES: [&str; 9] = [
        // Chromium's connectivity probe (captive-portal / network-time check)
        "www.google.com",
        "clients2.google.com",
        "update.googleapis.com",
        "accounts.google.com",
        "clientservices.googleapis.com",
        "safebrowsing.googleapis.com",
        "redirector.gvt1.com",
        "optimizationguide-pa.googleapis.com",
        "content-autofill.googleapis.com",
    ];
    let requests = hits.lock().unwrap().clone();
    let page_requests: Vec<&String> = requests
        .iter()
        .filter(|l| {
            let target = l.split_whitespace().nth(1).unwrap_or("");
            let host = target.trim_start_matches("http://").trim_start_matches("https://").split(['/', ':']).next().unwrap_or("");
            !BROWSER_SERVICES.contains(&host)
        })
        .collect();
    assert!(page_requests.is_empty(), "{page} made network requests: {page_requests:?}");
    let dom = String::from_utf8_lossy(&dom.stdout);
    let marker = match page {
        "index.html" => "c8.tw_bounce_disp_peak",
        "ch8.html" => "c8.acc_red_B",
        "ch5.html" => "c5.peak_2hz_01A",
        _ => "c4.optimal_fraction",
    };
    assert!(dom.contains(marker) && dom.contains("</footer>"), "{page}: rendered DOM holds the claims table and the provenance footer");
    let png = std::fs::read(&shot).expect("screenshot written");
    assert!(png.len() > 10_000 && png.starts_with(b"\x89PNG"), "{page}: screenshot is a real image");
}
