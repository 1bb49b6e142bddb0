//! `sheen serve` over plain HTTP, without a browser: the page is served,
//! and requests for files outside the scene's folder, or carrying another
//! site's `Host` or `Origin`, are refused. (The page itself is tested in
//! Chromium by serve_browser.rs.)

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_server_answers_only_for_its_own_folder_and_address() {
    let dir = std::env::temp_dir().join(format!("sheen-serve-http-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("scene")).unwrap();
    let scene = dir.join("scene");
    std::fs::write(dir.join("secret.sl"), "the secret text").unwrap();
    std::fs::write(scene.join("mine.sl"), "surface mine() { Ci = 1; }\n").unwrap();
    std::os::unix::fs::symlink(dir.join("secret.sl"), scene.join("link.sl")).unwrap();
    // A scene that does not parse: the server starts all the same.
    std::fs::write(scene.join("s.rib"), "WorldBegin\nSphere [1\n").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["serve", "s.rib", "--port", "0"])
        .current_dir(&scene)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let _server = Killed(child);
    let url = line.split_whitespace().find(|w| w.starts_with("http://127.0.0.1:")).expect("the address");
    let host = url.trim_start_matches("http://").trim_end_matches('/').to_string();
    let agent: ureq::Agent = ureq::Agent::config_builder().http_status_as_error(false).build().into();
    let get = |path: &str, headers: &[(&str, &str)]| {
        let mut request = agent.get(&format!("{url}{}", path.trim_start_matches('/')));
        for (k, v) in headers {
            request = request.header(*k, *v);
        }
        let mut response = request.call().unwrap();
        (response.status().as_u16(), response.body_mut().read_to_string().unwrap())
    };
    let (status, page) = get("/", &[]);
    assert_eq!(status, 200);
    assert!(page.contains("<title>sheen serve</title>"));
    assert_eq!(get("/api/source?file=mine.sl", &[]), (200, "surface mine() { Ci = 1; }\n".to_string()));
    assert_eq!(get("/api/source?builtin=plastic", &[]).0, 200);
    for name in ["../secret.sl", "link.sl", "%2Fetc%2Fpasswd", "sub%2F..%2F..%2Fsecret.sl"] {
        let (status, body) = get(&format!("/api/source?file={name}"), &[]);
        assert_eq!(status, 403, "{name}: {body}");
        assert!(!body.contains("the secret text"), "{name}: {body}");
    }
    let absolute = dir.join("secret.sl").display().to_string();
    assert_eq!(get(&format!("/api/source?file={absolute}"), &[]).0, 403);
    let put = agent.put(&format!("{url}api/source?file=../secret.sl")).send("changed").unwrap();
    assert_eq!(put.status().as_u16(), 403);
    assert_eq!(std::fs::read_to_string(dir.join("secret.sl")).unwrap(), "the secret text");
    assert_eq!(get("/../secret.sl", &[]).0, 404);
    // Another site's page reaching the server through a name of its own,
    // or opening its WebSocket.
    assert_eq!(get("/", &[("Host", "evil.example:80")]).0, 403);
    assert_eq!(get("/ws", &[("Origin", "http://evil.example")]).0, 403);
    assert_eq!(get("/", &[("Host", &host), ("Origin", &format!("http://{host}"))]).0, 200);
    let _ = std::fs::remove_dir_all(&dir);
}
