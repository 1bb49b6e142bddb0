//! `sheen serve` driven in a real headless browser: Debian's Chromium
//! through chromedriver, spoken to over WebDriver's HTTP and JSON.
//!
//! On a small version of the bench's `spheres` scene: the page loads and
//! shows exactly the image `sheen render` writes; a slider sets `Kd` of the
//! first `plastic` instance and the page then shows exactly what
//! `sheen render` makes of the RIB with that value written in; a second
//! tab sees the same image and values, and its own edit reaches the
//! first; a saved typo shows `sheen check`'s text with the line marked,
//! and the fix renders again; a RIB broken on disk shows its error with
//! the server still up, and RIB and shader changed on disk render again;
//! files outside the scene's folder are refused.
//!
//! It needs /usr/bin/chromium and /usr/bin/chromedriver (the Debian
//! packages `chromium` and `chromium-driver`), so it is ignored by plain
//! `cargo test`; scripts/test.sh installs them and runs it with
//! `--ignored`.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";
const PLASTIC: &str = include_str!("../../../shaders/plastic.sl");
/// How long any one thing the page should do may take (CI is slow).
const PATIENCE: Duration = Duration::from_secs(90);

/// A small `spheres`: the bench scene's lights, camera and shaders, eight
/// spheres each with its own `plastic`, 160×90. `kd` is written into the
/// first sphere's `Surface` when given.
fn scene(kd: Option<f32>) -> String {
    let mut rib = String::from(
        r#"Option "searchpath" "shader" [".:&"]
Format 160 90 1
PixelSamples 2 2
PixelFilter "gaussian" 2 2
ShadingRate 1
Display "spheres.png" "png" "rgba"
Projection "perspective" "fov" [40]
Translate 0 0 8
WorldBegin
LightSource "ambientlight" 1 "intensity" [0.08]
LightSource "distantlight" 2 "intensity" [0.9] "from" [-4 6 -5] "to" [0 0 0]
LightSource "pointlight" 3 "intensity" [40] "from" [5 4 -6] "lightcolor" [1 0.9 0.8]
"#,
    );
    let colours = ["0.9 0.3 0.2", "0.2 0.7 0.3", "0.3 0.4 0.9", "0.8 0.8 0.2"];
    for i in 0..8 {
        let (x, y) = ((i % 4) as f32 * 2.4 - 3.6, (i / 4) as f32 * 2.0 - 1.0);
        let extra = match (i, kd) {
            (0, Some(kd)) => format!(r#" "Kd" [{kd}]"#),
            _ => String::new(),
        };
        rib += &format!(
            "AttributeBegin\nTranslate {x} {y} 0\nColor [{}]\nSurface \"plastic\" \"uniform float roughness\" [0.1]{extra}\nSphere 0.9 -0.9 0.9 360\nAttributeEnd\n",
            colours[i % 4]
        );
    }
    rib + "WorldEnd\n"
}

/// The RGB bytes `sheen render` writes for `rib`, rendered in `dir`.
fn rendered(dir: &Path, rib: &str) -> Vec<u8> {
    std::fs::write(dir.join("reference.rib"), rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["render", "reference.rib"])
        .current_dir(dir)
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    assert!(out.status.success(), "sheen render failed:\n{}", String::from_utf8_lossy(&out.stderr));
    let decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(dir.join("spheres.png")).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height, info.color_type), (160, 90, png::ColorType::Rgba));
    std::fs::remove_file(dir.join("spheres.png")).unwrap();
    buf[..info.buffer_size()].chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// A child process killed when the test ends, however it ends.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A WebDriver session of chromedriver's.
struct Browser {
    agent: ureq::Agent,
    base: String,
    _driver: Killed,
}

impl Browser {
    fn start(profile: &Path) -> Browser {
        let port = free_port();
        let driver = Killed(
            Command::new(CHROMEDRIVER)
                .arg(format!("--port={port}"))
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("chromedriver starts"),
        );
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(PATIENCE))
            .build()
            .into();
        let root = format!("http://127.0.0.1:{port}");
        let t = Instant::now();
        while agent.get(&format!("{root}/status")).call().is_err() {
            assert!(t.elapsed() < PATIENCE, "chromedriver did not answer");
            std::thread::sleep(Duration::from_millis(100));
        }
        let args = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1400,1000",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain([format!("--user-data-dir={}", profile.display())])
        .collect::<Vec<_>>();
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": CHROMIUM, "args": args},
        }}});
        let mut browser = Browser { agent, base: root.clone(), _driver: driver };
        let session = browser.call("POST", "/session", caps);
        let id = session["sessionId"].as_str().unwrap_or_else(|| panic!("no session: {session}")).to_string();
        browser.base = format!("{root}/session/{id}");
        browser
    }

    /// A WebDriver command; its `value`.
    fn call(&self, method: &str, path: &str, body: Value) -> Value {
        let url = format!("{}{path}", self.base);
        let response = match method {
            "GET" => self.agent.get(&url).call(),
            "DELETE" => self.agent.delete(&url).call(),
            _ => self.agent.post(&url).header("Content-Type", "application/json").send(body.to_string()),
        };
        let mut response = response.unwrap_or_else(|e| panic!("{method} {path}: {e}"));
        let text = response.body_mut().read_to_string().unwrap();
        let value: Value = serde_json::from_str(&text).unwrap_or_else(|_| panic!("not JSON: {text}"));
        if value["value"]["error"].is_string() {
            panic!("{method} {path}: {}", value["value"]);
        }
        value.get("value").cloned().unwrap_or(value)
    }

    fn script(&self, script: &str, args: Value) -> Value {
        self.call("POST", "/execute/sync", json!({"script": script, "args": args}))
    }

    /// A script that calls its last argument with the result.
    fn script_async(&self, script: &str) -> Value {
        self.call("POST", "/execute/async", json!({"script": script, "args": []}))
    }

    /// Waits until `script` returns something truthy; that.
    fn wait(&self, what: &str, script: &str) -> Value {
        let t = Instant::now();
        loop {
            let v = self.script(script, json!([]));
            if !(v.is_null() || v == json!(false) || v == json!("") || v == json!(0)) {
                return v;
            }
            assert!(t.elapsed() < PATIENCE, "waited too long for {what}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The generation of the last finished render the page shows.
    fn done(&self) -> u64 {
        self.script("return Number(document.body.dataset.done || 0)", json!([])).as_u64().unwrap()
    }

    /// Waits for a finished render newer than `after`; its generation.
    fn wait_render(&self, after: u64) -> u64 {
        let script = format!("const d = Number(document.body.dataset.done || 0); return d > {after} ? d : 0");
        self.wait("a render to finish", &script).as_u64().unwrap()
    }

    /// The canvas's RGB bytes.
    fn image(&self) -> Vec<u8> {
        let v = self.script(
            "const c = document.getElementById('image');
             const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
             const rgb = [];
             for (let i = 0; i < d.length; i += 4) rgb.push(d[i], d[i + 1], d[i + 2]);
             return [c.width, c.height, rgb];",
            json!([]),
        );
        assert_eq!((v[0].as_u64(), v[1].as_u64()), (Some(160), Some(90)), "the canvas's size");
        v[2].as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as u8).collect()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.agent.delete(&self.base).call();
    }
}

/// `sheen serve` on a free port; its address.
fn serve(dir: &Path, rib: &str) -> (Killed, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["serve", rib, "--port", "0"])
        .current_dir(dir)
        .env("SHEEN_SHADER_CACHE", "off")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.split_whitespace().find(|w| w.starts_with("http://127.0.0.1:")).unwrap_or_else(|| {
        panic!("no address in {line:?}");
    });
    (Killed(child), url.to_string())
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

/// Compares images without printing them.
fn same_image(shown: &[u8], expected: &[u8], what: &str) {
    assert!(
        shown == expected,
        "{what}: {} of {} bytes differ ({} shown, {} expected)",
        differing(shown, expected),
        expected.len(),
        shown.len(),
        expected.len()
    );
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-serve-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
#[ignore = "needs Debian's chromium and chromium-driver; scripts/test.sh installs them and runs this with --ignored"]
fn serve_in_a_browser() {
    assert!(
        Path::new(CHROMIUM).exists() && Path::new(CHROMEDRIVER).exists(),
        "this test needs {CHROMIUM} and {CHROMEDRIVER} (apt-get install chromium chromium-driver)"
    );
    let dir = scratch("browser");
    std::fs::write(dir.join("plastic.sl"), PLASTIC).unwrap();
    let before = rendered(&dir, &scene(None));
    let after = rendered(&dir, &scene(Some(1.0)));
    assert!(differing(&before, &after) > 100, "Kd 1 should brighten the first sphere");
    std::fs::write(dir.join("spheres.rib"), scene(None)).unwrap();
    let (_server, url) = serve(&dir, "spheres.rib");
    let browser = Browser::start(&dir.join("profile"));

    // The page loads and shows the image `sheen render` writes.
    browser.call("POST", "/url", json!({"url": url}));
    let first = browser.wait_render(0);
    same_image(&browser.image(), &before, "the page's image is not sheen render's");

    // Every instance is listed, with the RIB's value and the default.
    let listed = browser.script("return document.querySelectorAll('#instances details').length", json!([]));
    assert_eq!(listed, json!(11), "3 lights and 8 plastics");
    let about = browser.script(
        "return document.querySelector('input.slider[data-param=\"roughness\"]').closest('.param').textContent",
        json!([]),
    );
    assert!(about.as_str().unwrap().contains("RIB: 0.1 · default: 0.1"), "{about}");

    // A slider sets Kd of the first plastic: the new image is the one
    // `sheen render` makes with that Kd in the RIB.
    browser.script(
        "const s = document.querySelector('details[data-instance=\"3\"] input.slider[data-param=\"Kd\"]');
         s.value = '1'; s.dispatchEvent(new Event('input'));",
        json!([]),
    );
    let edited = browser.wait_render(first);
    same_image(
        &browser.image(),
        &after,
        "after the slider, the page's image is not sheen render's with Kd 1",
    );

    // A second tab sees the same image and value; its edit reaches the first.
    let tab1 = browser.call("GET", "/window", Value::Null);
    let tab2 = browser.call("POST", "/window/new", json!({"type": "tab"}))["handle"].clone();
    browser.call("POST", "/window", json!({"handle": tab2}));
    browser.call("POST", "/url", json!({"url": url}));
    browser
        .wait("the scene in the second tab", "return document.querySelectorAll('#instances details').length");
    browser.wait("the image in the second tab", "return Number(document.body.dataset.buckets || 0) > 0");
    assert_eq!(browser.done(), edited);
    same_image(&browser.image(), &after, "the second tab's image");
    let kd = browser.script(
        "return document.querySelector('input[type=number][data-instance=\"3\"][data-param=\"Kd\"]').value",
        json!([]),
    );
    assert_eq!(kd, json!("1"));
    browser.script(
        "const s = document.querySelector('details[data-instance=\"3\"] input.slider[data-param=\"Kd\"]');
         s.value = '0.5'; s.dispatchEvent(new Event('input'));",
        json!([]),
    );
    let back = browser.wait_render(edited);
    let tab2_image = browser.image();
    same_image(&tab2_image, &before, "Kd back to 0.5 in the second tab");
    browser.call("POST", "/window", json!({"handle": tab1}));
    browser.wait_render(back - 1);
    same_image(&browser.image(), &tab2_image, "both tabs show one image");
    let kd = browser.script(
        "return document.querySelector('input[type=number][data-instance=\"3\"][data-param=\"Kd\"]').value",
        json!([]),
    );
    assert_eq!(kd, json!("0.5"), "the second tab's edit is shown in the first");

    // A typo saved from the editor: `sheen check`'s text, the line marked,
    // and no render.
    let check = |name: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
            .args(["check", name])
            .current_dir(&dir)
            .output()
            .unwrap();
        String::from_utf8(out.stderr).unwrap()
    };
    let typo_line = PLASTIC.lines().position(|l| l.contains("Oi = Os;")).unwrap() + 1;
    let typo = PLASTIC.replace("Oi = Os;", "Oi = Oz;");
    browser.wait(
        "plastic.sl in the editor",
        "return document.getElementById('code').value.includes('surface plastic')",
    );
    let rendered_before = browser.done();
    browser.script(
        "const c = document.getElementById('code'); c.value = arguments[0];
         c.dispatchEvent(new Event('input')); document.getElementById('save').click();",
        json!([typo]),
    );
    let shown = browser.wait(
        "the diagnostics",
        "const t = document.getElementById('diagnostics').textContent; return t.includes('error') ? t : ''",
    );
    assert_eq!(shown.as_str().unwrap(), check("plastic.sl"), "the page's diagnostics are not sheen check's");
    assert!(shown.as_str().unwrap().contains(&format!("plastic.sl:{typo_line}:")), "{shown}");
    let marked = browser.script(
        "return [...document.querySelectorAll('#gutter span.error')].map((s) => s.textContent)
                .concat([...document.querySelectorAll('#marks div.error')].map((m) => 'mark ' + m.dataset.line))",
        json!([]),
    );
    assert_eq!(marked, json!([typo_line.to_string(), format!("mark {typo_line}")]));
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(browser.done(), rendered_before, "a shader that does not compile is not rendered");

    // The fix compiles, the diagnostics clear, and it renders again.
    browser.script(
        "const c = document.getElementById('code'); c.value = arguments[0];
         c.dispatchEvent(new Event('input')); document.getElementById('save').click();",
        json!([PLASTIC]),
    );
    let fixed = browser.wait_render(rendered_before);
    let shown = browser.script("return document.getElementById('diagnostics').textContent", json!([]));
    assert_eq!(shown, json!("0 errors, 0 warnings\n"));
    same_image(&browser.image(), &before, "the page shows another image");

    // Another editor breaks the RIB on disk: the page shows the error and
    // the server stays up; mending it renders again.
    std::fs::write(dir.join("spheres.rib"), scene(None).replace("Sphere 0.9", "Sphere [0.9")).unwrap();
    let error = browser.wait(
        "the RIB's error",
        "const t = document.getElementById('load-messages').textContent; return t.includes('spheres.rib:') ? t : ''",
    );
    assert!(error.as_str().unwrap().contains("spheres.rib:"), "{error}");
    std::fs::write(dir.join("spheres.rib"), scene(Some(1.0))).unwrap();
    browser.wait_render(fixed);
    browser.wait("the error to go", "return document.getElementById('load-messages').textContent === ''");
    // The broken file may have been rendered too (what parsed of it):
    // the mended one is the render that follows.
    let t = Instant::now();
    while browser.image() != after {
        assert!(t.elapsed() < PATIENCE, "the RIB changed on disk was not rendered again");
        std::thread::sleep(Duration::from_millis(100));
    }

    // Another editor changes the shader on disk: the page renders it.
    let brighter = PLASTIC.replace("float Kd = 0.5;", "float Kd = 1;");
    assert_ne!(brighter, PLASTIC);
    std::fs::write(dir.join("plastic.sl"), &brighter).unwrap();
    let all_kd_1 = rendered(&dir, &scene(Some(1.0)).replace(r#" "Kd" [1]"#, ""));
    assert!(differing(&all_kd_1, &after) > 100);
    let t = Instant::now();
    while browser.image() != all_kd_1 {
        assert!(t.elapsed() < PATIENCE, "the shader changed on disk was not rendered");
        std::thread::sleep(Duration::from_millis(100));
    }
    std::fs::write(dir.join("plastic.sl"), PLASTIC).unwrap();

    // Files outside the scene's folder are refused.
    std::fs::write(dir.parent().unwrap().join(format!("sheen-serve-{}-secret.sl", std::process::id())), "x")
        .unwrap();
    let statuses = browser.script_async(&format!(
        "const done = arguments[arguments.length - 1];
         const names = ['plastic.sl', '../sheen-serve-{}-secret.sl', '/etc/passwd', '%2Fetc%2Fpasswd'];
         Promise.all(names.map((n) => fetch('/api/source?file=' + n).then((r) => r.status))).then(done);",
        std::process::id()
    ));
    assert_eq!(statuses, json!([200, 403, 403, 403]));
    let _ = std::fs::remove_file(
        dir.parent().unwrap().join(format!("sheen-serve-{}-secret.sl", std::process::id())),
    );
    drop(browser);
    let _ = std::fs::remove_dir_all(&dir);
}
