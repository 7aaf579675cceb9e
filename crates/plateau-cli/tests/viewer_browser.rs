//! Opens the page of `plateau export --html` in headless Chromium (when `/usr/bin/chromium`
//! exists): its screenshot must show the surface, with both the WebGL path and the 2D-canvas
//! fallback, and the page must log no JavaScript error.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";

fn plateau(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_plateau"))
        .args(args)
        .output()
        .expect("the plateau binary runs");
    assert!(
        out.status.success(),
        "plateau {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs Chromium headless with `extra` flags on `url`; returns (stdout, stderr).
fn chromium(profile: &Path, extra: &[String], url: &str) -> (String, String) {
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("chromium starts");
    // Read the pipes on threads so a chatty browser cannot block on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut out, &mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    (t_out.join().unwrap(), t_err.join().unwrap())
}

fn assert_no_js_errors(stderr: &str) {
    for line in stderr.lines() {
        assert!(
            !line.contains("Uncaught") && !line.contains("ERROR:CONSOLE"),
            "JavaScript error: {line}"
        );
    }
}

/// Pixels of the surface: its front colour is blue-grey under any of the lights.
fn surface_pixels(png_path: &Path) -> (usize, usize) {
    let file = std::fs::File::open(png_path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let n = (info.width * info.height) as usize;
    let surface = px
        .chunks(channels)
        .filter(|p| p[2] as i32 > p[0] as i32 + 25)
        .count();
    (surface, n)
}

#[test]
fn the_viewer_draws_the_surface_in_headless_chromium() {
    if !Path::new(CHROMIUM).exists() {
        println!("skipped: chromium not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("sphere.ply");
    let html = dir.path().join("sphere.html");
    plateau(&[
        "generate",
        "icosphere",
        "--level",
        "3",
        "-o",
        mesh.to_str().unwrap(),
    ]);
    plateau(&[
        "export",
        mesh.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
    ]);
    let url = format!("file://{}", html.display());

    // The script ran: it filled in the counts and the drawing mode.
    let (dom, stderr) = chromium(&dir.path().join("p0"), &["--dump-dom".into()], &url);
    assert_no_js_errors(&stderr);
    assert!(dom.contains("642 vertices, 1280 triangles"), "{dom}");
    assert!(dom.contains(">WebGL<"), "WebGL was not available: {dom}");

    for (k, suffix) in ["", "#canvas2d"].iter().enumerate() {
        let shot = dir.path().join(format!("shot{k}.png"));
        let (_, stderr) = chromium(
            &dir.path().join(format!("p{}", k + 1)),
            &[
                format!("--screenshot={}", shot.display()),
                "--window-size=400,300".into(),
            ],
            &format!("{url}{suffix}"),
        );
        assert_no_js_errors(&stderr);
        let (surface, n) = surface_pixels(&shot);
        // The sphere fills a disk of radius 0.9 × 150 px: about 45% of the 400×300 window.
        assert!(
            surface as f64 > 0.3 * n as f64,
            "{suffix}: only {surface} of {n} pixels show the surface"
        );
    }
}
