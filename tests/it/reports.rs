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
    let candidates = [
        std::env::var("CHROMIUM").unwrap_or_default(),
        "/usr/bin/chromium".into(),
        "/usr/bin/chromium-browser".into(),
        "/usr/bin/google-chrome".into(),
    ];
    candidates.into_iter().filter(|c| !c.is_empty()).map(PathBuf::from).find(|p| p.exists())
}

#[test]
fn index_scoreboard_lists_every_claim() {
    let t = TempDir::new("index");
    let o = mrlab(&[
        "report",
        "index",
        "--out",
        t.path().to_str().unwrap(),
        "--work",
        t.path().join("work").to_str().unwrap(),
    ]);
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
        assert!(
            std::env::var("MRLAB_REQUIRE_BROWSER").is_err(),
            "MRLAB_REQUIRE_BROWSER is set but no Chromium was found"
        );
        mrlab_refdata::shared::skip(
            "index_renders_in_headless_chromium_without_network",
            "no chromium (install Debian's chromium; .ci/run does)",
        );
        return;
    };
    let t = TempDir::new("chromium");
    let o = mrlab(&[
        "report",
        "all",
        "--no-rrd",
        "--out",
        t.path().to_str().unwrap(),
        "--work",
        t.path().join("work").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for page in ["index.html", "ch4.html", "ch5.html", "ch6.html", "ch7.html", "ch8.html"] {
        render_without_network(&browser, t.path(), page);
        for width in [1400, 800] {
            let clipped = layout_overflows(&browser, t.path(), page, width);
            assert!(
                clipped.is_empty(),
                "{page} at {width} px: {} elements need horizontal scrolling or clip their text:\n{}",
                clipped.len(),
                clipped.join("\n")
            );
        }
        // at a desktop width no word or file name is broken inside a header or a cell (lines
        // may break at spaces, hyphens, dashes and the ellipsis of an interval, not inside
        // `chapter` or `ch4.html`)
        let broken = probe(&browser, t.path(), page, 1400, BROKEN_WORDS);
        assert!(
            broken.is_empty(),
            "{page} at 1400 px: {} words broken inside a table cell:\n{}",
            broken.len(),
            broken.join("\n")
        );
    }
    // every figure is also a print PNG (300 dpi) and an SVG, both named in its caption
    let ch4 = std::fs::read_to_string(t.path().join("ch4.html")).unwrap();
    let lists: Vec<&str> =
        ch4.match_indices("[Files: figures/ch4/").map(|(i, _)| &ch4[i + 8..i + ch4[i..].find(']').unwrap()]).collect();
    assert!(lists.len() >= 5, "{lists:?}");
    for list in lists {
        let files: Vec<&str> = list.split(", ").map(|f| f.trim_end_matches(" (300 dpi)")).collect();
        assert_eq!(files.len(), 2, "{list}");
        let png = std::fs::read(t.path().join(files[0])).unwrap_or_else(|e| panic!("{}: {e}", files[0]));
        assert!(png.starts_with(b"\x89PNG"), "{}", files[0]);
        // IHDR width/height (big-endian at bytes 16..24): three times the 800 px screen figure
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
        assert!(w >= 2400, "{}: {w} px wide", files[0]);
        assert!(png.windows(4).any(|c| c == b"pHYs"), "{}: resolution recorded", files[0]);
        let svg = std::fs::read_to_string(t.path().join(files[1])).unwrap_or_else(|e| panic!("{}: {e}", files[1]));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("<text"), "{}", files[1]);
    }
}

/// Lays the page out at `width` px in headless Chromium and lists the elements whose content is
/// wider than their box: the page itself, a table wider than its container, or a cell whose
/// text is clipped (scrollWidth > clientWidth). The probe runs on a copy of the page with a
/// script added (the page's own CSP allows none).
fn layout_overflows(browser: &std::path::Path, dir: &std::path::Path, page: &str, width: u32) -> Vec<String> {
    probe(browser, dir, page, width, OVERFLOWS)
}

/// Every word of a table cell laid out on more than one line: each run of characters between
/// spaces, hyphens, dashes and ellipses is a DOM range, and a range whose boxes sit at two
/// heights was broken inside.
const BROKEN_WORDS: &str = r#"<script>addEventListener('load',()=>{const bad=[];
document.querySelectorAll('td,th').forEach(c=>{const w=document.createTreeWalker(c,NodeFilter.SHOW_TEXT);let n;
while((n=w.nextNode())){const re=/[^\s\-\u2010\u2011\u2013\u2014\u2026]+/g;let m;while((m=re.exec(n.data))){const r=document.createRange();
r.setStart(n,m.index);r.setEnd(n,m.index+m[0].length);const tops=new Set([...r.getClientRects()].filter(x=>x.width>0).map(x=>Math.round(x.top)));
if(tops.size>1)bad.push(c.tagName.toLowerCase()+' "'+m[0].slice(0,40)+'" in "'+c.textContent.slice(0,50)+'"');}}});
const p=document.createElement('pre');p.id='overflow-probe';p.textContent=JSON.stringify(bad);document.body.appendChild(p);});</script>"#;

/// Lays the page out at `width` px with `script` added and returns the list it writes into
/// `<pre id="overflow-probe">`.
fn probe(browser: &std::path::Path, dir: &std::path::Path, page: &str, width: u32, script: &str) -> Vec<String> {
    let kind = if script == BROKEN_WORDS { "words" } else { "overflow" };
    let html = std::fs::read_to_string(dir.join(page)).unwrap();
    let csp_start = html.find("<meta http-equiv=\"Content-Security-Policy\"").expect("CSP meta");
    let csp_end = csp_start + html[csp_start..].find('>').unwrap() + 1;
    let probed = format!("{}{}", &html[..csp_start], &html[csp_end..]).replace("</body>", &format!("{script}</body>"));
    let copy = dir.join(format!("probe-{kind}-{width}-{page}"));
    std::fs::write(&copy, probed).unwrap();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--hide-scrollbars",
            &format!("--user-data-dir={}", dir.join(format!("profile-probe-{kind}-{width}")).display()),
            &format!("--window-size={width},1000"),
            "--virtual-time-budget=5000",
            "--dump-dom",
            &format!("file://{}", copy.display()),
        ])
        .output()
        .expect("run chromium --dump-dom");
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom
        .find("<pre id=\"overflow-probe\">")
        .unwrap_or_else(|| panic!("{page}: the layout probe did not run: {}", String::from_utf8_lossy(&out.stderr)));
    let body = &dom[start + "<pre id=\"overflow-probe\">".len()..];
    let json = &body[..body.find("</pre>").unwrap()];
    let json = json.replace("&quot;", "\"").replace("&gt;", ">").replace("&lt;", "<").replace("&amp;", "&");
    serde_json::from_str::<Vec<String>>(&json).unwrap_or_else(|e| panic!("{page}: probe output {json}: {e}"))
}

/// The page, a table wider than its container, or a cell whose text is clipped.
const OVERFLOWS: &str = r#"<script>addEventListener('load',()=>{const bad=[];const de=document.documentElement;
if(de.scrollWidth>de.clientWidth+1)bad.push('page '+de.scrollWidth+' > '+de.clientWidth);
document.querySelectorAll('table').forEach((t,i)=>{const cap=t.caption?t.caption.textContent.slice(0,70):'table '+i;
const w=t.parentElement.clientWidth;const r=t.getBoundingClientRect().width;if(t.scrollWidth>t.clientWidth+1||r>w+1)bad.push('table "'+cap+'": '+Math.round(r)+' px in '+w+' px');});
document.querySelectorAll('td,th').forEach(c=>{if(c.scrollWidth>c.clientWidth+1)bad.push('cell "'+c.textContent.slice(0,50)+'": '+c.scrollWidth+' > '+c.clientWidth);});
const p=document.createElement('pre');p.id='overflow-probe';p.textContent=JSON.stringify(bad);document.body.appendChild(p);});</script>"#;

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
        // a connection that sends no request line within 2 s fetched nothing (Chromium opens
        // speculative connections to the proxy); every fetch starts with `METHOD target`
        .filter(|l| !l.trim().is_empty())
        .filter(|l| {
            let target = l.split_whitespace().nth(1).unwrap_or("");
            let host = target
                .trim_start_matches("http://")
                .trim_start_matches("https://")
                .split(['/', ':'])
                .next()
                .unwrap_or("");
            !BROWSER_SERVICES.contains(&host)
        })
        .collect();
    assert!(page_requests.is_empty(), "{page} made network requests: {page_requests:?}");
    let dom = String::from_utf8_lossy(&dom.stdout);
    let marker = match page {
        "index.html" => "c8.tw_bounce_disp_peak",
        "ch8.html" => "c8.acc_red_B",
        "ch5.html" => "c5.peak_2hz_01A",
        "ch6.html" => "c6.force_model3",
        "ch7.html" => "c7.max_force_3hz",
        _ => "c4.optimal_fraction",
    };
    assert!(
        dom.contains(marker) && dom.contains("</footer>"),
        "{page}: rendered DOM holds the claims table and the provenance footer"
    );
    let png = std::fs::read(&shot).expect("screenshot written");
    assert!(png.len() > 10_000 && png.starts_with(b"\x89PNG"), "{page}: screenshot is a real image");
}
