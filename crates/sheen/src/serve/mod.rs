//! `sheen serve scene.rib`: live look-dev in the browser.
//!
//! A web server on 127.0.0.1 serves one page (`page.html`, embedded: no
//! build step, nothing fetched) and a WebSocket. The page lists every
//! shader instance of the scene with its parameters, shows the render as
//! its buckets finish, and opens each shader's source in an editor.
//!
//! One worker thread owns the scene ([`session::Session`]) and does
//! everything to it in turn: the page's edits, saved shaders and files
//! changed on disk queue up as [`Command`]s, and a new one cancels the
//! render in flight (the renderer asks between buckets). So however many
//! tabs edit at once, there is one scene and one image, and every tab is
//! sent the same buckets and values. The page may read and write files
//! under the scene's folder only; requests naming others, or carrying
//! another `Host` than the server's own address, are refused.

pub mod session;

use axum::extract::ws::{Message as WsMessage, WebSocket, WebSocketUpgrade};
use axum::extract::{Query, Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde_json::{json, Value};
use session::{Message, Session};
use sheen_reyes::{FinishedBucket, PixelData, Progress};
use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, OnceLock};
use std::time::{Duration, Instant};
use tokio::sync::broadcast;

/// The port `sheen serve` listens on when `--port` gives none.
pub const DEFAULT_PORT: u16 = 7878;

/// The page, with its script and styles.
const PAGE: &str = include_str!("page.html");

/// Something for the worker to do.
#[derive(Debug)]
pub enum Command {
    /// Render what is loaded (at start).
    Render,
    /// Set a shader instance's parameter.
    Set { instance: usize, param: String, value: Value, at: Instant },
    /// Write a shader file and compile it.
    Save { file: PathBuf, text: String },
    /// A file under the scene's folder changed on disk.
    Changed(PathBuf),
}

/// What every page is sent: JSON messages, and buckets of pixels.
#[derive(Clone, Debug)]
enum Event {
    Text(String),
    Pixels(Arc<Vec<u8>>),
}

/// The image as rendered so far, 8-bit RGBA over black (what the page's
/// canvas holds), for pages that connect in the middle.
#[derive(Default)]
struct Picture {
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

/// How long a file must go unchanged before a change on disk is read.
const FILE_SETTLE: Duration = Duration::from_millis(60);

/// What the server's threads share.
struct Shared {
    queue: Mutex<VecDeque<Command>>,
    wake: Condvar,
    /// Set when a command arrives: the render in flight stops.
    cancel: AtomicBool,
    events: broadcast::Sender<Event>,
    picture: Mutex<Picture>,
    /// The last scene listing, render status and diagnostics per shader
    /// file, sent to a page when it connects.
    scene: Mutex<String>,
    status: Mutex<String>,
    diagnostics: Mutex<HashMap<String, String>>,
    folder: PathBuf,
    /// `Host` values a request may carry (the server's own addresses).
    hosts: Vec<String>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Shared {
    fn push(&self, command: Command) {
        let mut queue = lock(&self.queue);
        queue.push_back(command);
        self.cancel.store(true, Ordering::SeqCst);
        self.wake.notify_one();
    }

    /// Every queued command, waiting for one; the cancel flag is cleared
    /// under the same lock, so a command queued after this cancels the
    /// next render.
    fn take(&self) -> Vec<Command> {
        let mut queue = lock(&self.queue);
        while queue.is_empty() {
            queue = self.wake.wait(queue).unwrap_or_else(|e| e.into_inner());
        }
        // An editor writing a file truncates it first and may write it in
        // pieces: a change on disk is read once the file has been quiet for
        // a moment, not half-written.
        while queue.iter().any(|c| matches!(c, Command::Changed(_))) {
            let queued = queue.len();
            let (q, _) = self.wake.wait_timeout(queue, FILE_SETTLE).unwrap_or_else(|e| e.into_inner());
            queue = q;
            if queue.len() == queued {
                break;
            }
        }
        self.cancel.store(false, Ordering::SeqCst);
        queue.drain(..).collect()
    }

    fn send_text(&self, value: &Value) {
        let _ = self.events.send(Event::Text(value.to_string()));
    }
}

/// Runs `sheen serve`: false when it could not start (reported on
/// standard error).
/// `geometry_memory`: most bytes of diced geometry kept between renders.
pub fn run(rib: &Path, port: u16, threads: Option<usize>, geometry_memory: usize) -> bool {
    let mut session = match Session::open(rib) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return false;
        }
    };
    session.set_geometry_budget(geometry_memory);
    let runtime = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the server's threads: {e}");
            return false;
        }
    };
    runtime.block_on(serve(session, rib, port, threads))
}

async fn serve(session: Session, rib: &Path, port: u16, threads: Option<usize>) -> bool {
    let listener = match tokio::net::TcpListener::bind(("127.0.0.1", port)).await {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: cannot listen on 127.0.0.1:{port}: {e}; give another with --port");
            return false;
        }
    };
    let port = listener.local_addr().map(|a| a.port()).unwrap_or(port);
    let (events, _) = broadcast::channel(16384);
    let shared = Arc::new(Shared {
        queue: Mutex::new(VecDeque::new()),
        wake: Condvar::new(),
        cancel: AtomicBool::new(false),
        events,
        picture: Mutex::new(Picture::default()),
        scene: Mutex::new(session.to_json().to_string()),
        status: Mutex::new(json!({"type": "status", "text": "starting"}).to_string()),
        diagnostics: Mutex::new(HashMap::new()),
        folder: session.folder().to_path_buf(),
        hosts: vec![format!("127.0.0.1:{port}"), format!("localhost:{port}")],
    });
    let _watcher = watch(&shared);
    let worker = shared.clone();
    std::thread::spawn(move || work(session, &worker, threads));
    shared.push(Command::Render);

    let app = Router::new()
        .route("/", get(page))
        .route("/ws", get(socket))
        .route("/api/source", get(read_source).put(save_source))
        .layer(axum::middleware::from_fn_with_state(shared.clone(), only_own_host))
        .with_state(shared);
    println!("sheen serve: http://127.0.0.1:{port}/ shows {}; Ctrl-C stops it", rib.display());
    use std::io::Write;
    let _ = std::io::stdout().flush();
    match axum::serve(listener, app).await {
        Ok(()) => true,
        Err(e) => {
            eprintln!("error: the server stopped: {e}");
            false
        }
    }
}

/// Refuses a request whose `Host` is not the server's own address (a
/// page of another site reaching 127.0.0.1 through a name it controls),
/// and a WebSocket opened by another site's page.
async fn only_own_host(State(shared): State<Arc<Shared>>, request: Request, next: Next) -> Response {
    if !own_request(&shared.hosts, request.headers()) {
        return (StatusCode::FORBIDDEN, "this server answers only its own page on 127.0.0.1\n")
            .into_response();
    }
    next.run(request).await
}

/// Whether the request's `Host` (and `Origin`, when it has one) is this
/// server's own address.
fn own_request(hosts: &[String], headers: &axum::http::HeaderMap) -> bool {
    let get = |name| headers.get(name).and_then(|v| v.to_str().ok());
    let host_ok = get(header::HOST).is_some_and(|h| hosts.iter().any(|own| own == h));
    let origin_ok = get(header::ORIGIN).is_none_or(|o| hosts.iter().any(|h| o == format!("http://{h}")));
    host_ok && origin_ok
}

async fn page() -> Response {
    ([(header::CONTENT_TYPE, "text/html; charset=utf-8"), (header::CACHE_CONTROL, "no-store")], PAGE)
        .into_response()
}

/// `GET /api/source?file=NAME`: a file under the scene's folder;
/// `?builtin=NAME`: the source of a standard shader.
async fn read_source(
    State(shared): State<Arc<Shared>>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    if let Some(name) = q.get("builtin") {
        return match sheen_scene::stdlib::standard_shader(name) {
            Some(text) => text_response(StatusCode::OK, text.to_string()),
            None => text_response(StatusCode::NOT_FOUND, format!("there is no standard shader `{name}`\n")),
        };
    }
    let file = match file_in_folder(&shared.folder, q.get("file").map(String::as_str).unwrap_or("")) {
        Ok(f) => f,
        Err(refusal) => return refusal,
    };
    match std::fs::read(&file) {
        Ok(bytes) => text_response(StatusCode::OK, String::from_utf8_lossy(&bytes).into_owned()),
        Err(e) => text_response(StatusCode::NOT_FOUND, format!("cannot read it: {e}\n")),
    }
}

/// `PUT /api/source?file=NAME` with the new text: saved, compiled, and the
/// diagnostics sent to every page.
async fn save_source(
    State(shared): State<Arc<Shared>>,
    Query(q): Query<HashMap<String, String>>,
    text: String,
) -> Response {
    let file = match file_in_folder(&shared.folder, q.get("file").map(String::as_str).unwrap_or("")) {
        Ok(f) => f,
        Err(refusal) => return refusal,
    };
    shared.push(Command::Save { file, text });
    text_response(StatusCode::ACCEPTED, "saved; the diagnostics follow on the WebSocket\n".into())
}

fn text_response(status: StatusCode, text: String) -> Response {
    (status, [(header::CONTENT_TYPE, "text/plain; charset=utf-8"), (header::CACHE_CONTROL, "no-store")], text)
        .into_response()
}

/// A page's name of a file as the file, or the refusal to send back.
fn file_in_folder(folder: &Path, relative: &str) -> Result<PathBuf, Response> {
    session::file_in_folder(folder, relative)
        .map_err(|e| text_response(StatusCode::FORBIDDEN, format!("{e}\n")))
}

async fn socket(State(shared): State<Arc<Shared>>, upgrade: WebSocketUpgrade) -> Response {
    upgrade.on_upgrade(move |ws| talk(ws, shared))
}

/// One page's WebSocket: what is there now, then every event; the page's
/// edits go to the worker.
async fn talk(mut ws: WebSocket, shared: Arc<Shared>) {
    let mut events = shared.events.subscribe();
    if send_state(&mut ws, &shared).await.is_err() {
        return;
    }
    loop {
        tokio::select! {
            event = events.recv() => {
                let sent = match event {
                    Ok(Event::Text(t)) => ws.send(WsMessage::Text(t.into())).await,
                    Ok(Event::Pixels(p)) => ws.send(WsMessage::Binary((*p).clone().into())).await,
                    // Too slow a page missed buckets: send it the whole image.
                    Err(broadcast::error::RecvError::Lagged(_)) => send_state(&mut ws, &shared).await,
                    Err(broadcast::error::RecvError::Closed) => return,
                };
                if sent.is_err() {
                    return;
                }
            }
            message = ws.recv() => {
                match message {
                    Some(Ok(WsMessage::Text(t))) => from_page(&shared, t.as_str()),
                    Some(Ok(_)) => {}
                    _ => return,
                }
            }
        }
    }
}

/// The scene listing, the image so far, the status and the diagnostics.
async fn send_state(ws: &mut WebSocket, shared: &Shared) -> Result<(), axum::Error> {
    let scene = lock(&shared.scene).clone();
    ws.send(WsMessage::Text(scene.into())).await?;
    let pixels = {
        let p = lock(&shared.picture);
        (p.width > 0).then(|| bucket_message(0, p.width, p.height, [0, 0, p.width, p.height], &p.rgba))
    };
    if let Some(pixels) = pixels {
        ws.send(WsMessage::Binary(pixels.into())).await?;
    }
    let status = lock(&shared.status).clone();
    ws.send(WsMessage::Text(status.into())).await?;
    let diagnostics: Vec<String> = lock(&shared.diagnostics).values().cloned().collect();
    for d in diagnostics {
        ws.send(WsMessage::Text(d.into())).await?;
    }
    Ok(())
}

/// A message from a page: `{"type": "set", "instance": N, "param": NAME,
/// "value": [...]}`.
fn from_page(shared: &Shared, text: &str) {
    let Ok(message) = serde_json::from_str::<Value>(text) else { return };
    if message["type"] == "set" {
        let (Some(instance), Some(param)) = (message["instance"].as_u64(), message["param"].as_str()) else {
            return;
        };
        shared.push(Command::Set {
            instance: instance as usize,
            param: param.to_string(),
            value: message["value"].clone(),
            at: Instant::now(),
        });
    }
}

/// A bucket for the page: generation, image width and height, the
/// bucket's left, top, width and height (little-endian u32s), then its
/// RGBA bytes row by row.
fn bucket_message(generation: u32, width: u32, height: u32, rect: [u32; 4], rgba: &[u8]) -> Vec<u8> {
    let [x, y, w, h] = rect;
    let mut out = Vec::with_capacity(28 + (w * h * 4) as usize);
    for v in [generation, width, height, x, y, w, h] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for row in y..y + h {
        let start = ((row * width + x) * 4) as usize;
        out.extend_from_slice(&rgba[start..start + (w * 4) as usize]);
    }
    out
}

/// Watches the scene's folder; a changed file is a command for the
/// worker, which reads it to see whether it really changed.
fn watch(shared: &Arc<Shared>) -> Option<notify::RecommendedWatcher> {
    use notify::{EventKind, RecursiveMode, Watcher};
    let to = shared.clone();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        let Ok(event) = event else { return };
        if matches!(event.kind, EventKind::Access(_)) {
            return;
        }
        for path in event.paths {
            let watched = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| matches!(e.to_ascii_lowercase().as_str(), "rib" | "sl" | "h" | "slh"));
            if watched {
                to.push(Command::Changed(path));
            }
        }
    })
    .map_err(|e| eprintln!("warning: files changed on disk will not be noticed: {e}"))
    .ok()?;
    if let Err(e) = watcher.watch(&shared.folder, RecursiveMode::Recursive) {
        eprintln!("warning: files changed on disk will not be noticed: {e}");
        return None;
    }
    Some(watcher)
}

/// The worker: takes the queued commands, applies them to the scene in
/// order, and renders when something changed.
fn work(mut session: Session, shared: &Arc<Shared>, threads: Option<usize>) {
    let generation = AtomicU64::new(0);
    // The last render was stopped before it finished: it is done again
    // even when the commands that stopped it change nothing (a file
    // written with the text it had).
    let mut unfinished = false;
    loop {
        let mut render = false;
        let mut edited_at: Option<Instant> = None;
        let (mut reload, mut keep_edits) = (false, true);
        for command in shared.take() {
            match command {
                Command::Render => render = true,
                Command::Set { instance, param, value, at } => {
                    match session.set_param(instance, &param, &value) {
                        Ok(v) => {
                            shared.send_text(&Session::value_json(instance, &param, &v));
                            render = true;
                            edited_at = Some(edited_at.map_or(at, |e| e.min(at)));
                        }
                        Err(e) => shared.send_text(&json!({"type": "error", "text": e})),
                    }
                }
                Command::Save { file, text } => match session.save_shader(&file, &text) {
                    Ok((messages, ok)) => {
                        send_diagnostics(shared, &session, &file, &messages);
                        reload |= ok;
                    }
                    Err(e) => shared.send_text(&json!({"type": "error", "text": e})),
                },
                Command::Changed(file) => {
                    if session.changed_on_disk(&file) {
                        if session.is_scene_file(&file) {
                            keep_edits = false;
                            reload = true;
                        } else if file.extension().is_some_and(|e| e == "sl" || e == "h") && file.is_file() {
                            // As for a save: a shader that does not compile
                            // is shown, and the scene keeps the last that did
                            // (read again, it would lose its instances).
                            let (messages, ok) = session.check_shader(&file);
                            send_diagnostics(shared, &session, &file, &messages);
                            reload |= ok;
                        } else {
                            reload = true;
                        }
                    }
                }
            }
        }
        if edited_at.is_some() && !reload {
            // Pages that connect later list the values as edited.
            *lock(&shared.scene) = session.to_json().to_string();
        }
        if reload {
            session.reload(keep_edits);
            let scene = session.to_json();
            *lock(&shared.scene) = scene.to_string();
            shared.send_text(&scene);
            render = true;
        }
        if (render || unfinished) && session.has_frame() {
            let g = generation.fetch_add(1, Ordering::Relaxed) as u32 + 1;
            unfinished = !render_once(&session, shared, threads, g, edited_at);
        }
    }
}

fn send_diagnostics(shared: &Shared, session: &Session, file: &Path, messages: &[Message]) {
    let name = file.strip_prefix(session.folder()).unwrap_or(file).to_string_lossy().into_owned();
    let errors = messages.iter().filter(|m| m.severity == sheen_diag::Severity::Error).count();
    let warnings = messages.iter().filter(|m| m.severity == sheen_diag::Severity::Warning).count();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    // What `sheen check NAME` prints, its count line included.
    let text: String = messages.iter().map(|m| m.text.as_str()).collect::<String>()
        + &format!("{}, {}\n", plural(errors, "error"), plural(warnings, "warning"));
    let value = json!({
        "type": "diagnostics", "file": name, "text": text,
        "items": messages.iter().map(Message::to_json).collect::<Vec<_>>(),
    });
    lock(&shared.diagnostics).insert(name, value.to_string());
    shared.send_text(&value);
}

/// One render, its buckets sent as they finish; whether it finished.
fn render_once(
    session: &Session,
    shared: &Arc<Shared>,
    threads: Option<usize>,
    generation: u32,
    edited_at: Option<Instant>,
) -> bool {
    let start = Instant::now();
    shared.send_text(&json!({"type": "start", "generation": generation}));
    let live = Arc::new(LiveRender {
        shared: shared.clone(),
        generation,
        since: edited_at.unwrap_or(start),
        first_bucket: OnceLock::new(),
        last_report: Mutex::new(start),
    });
    let result = session.render(live.clone(), threads);
    let cancelled = shared.cancel.load(Ordering::SeqCst);
    let ms = |d: Duration| (d.as_secs_f64() * 1e4).round() / 10.0;
    let first = live.first_bucket.get().map(|d| ms(*d));
    let messages: Vec<Value> =
        result.as_ref().map(|(_, m)| m.iter().map(Message::to_json).collect()).unwrap_or_default();
    let took = ms(start.elapsed());
    let (diced, reused) =
        result.as_ref().map_or((0, 0), |(o, _)| (o.stats.diced_grids, o.stats.reused_grids));
    let text = if cancelled {
        "cancelled by a newer edit".to_string()
    } else {
        format!("rendered in {took} ms ({diced} grids diced, {reused} kept from the last render)")
    };
    let status = json!({
        "type": "status", "generation": generation, "done": !cancelled, "cancelled": cancelled,
        "ms": took, "first_bucket_ms": first, "messages": messages, "text": text,
        "diced_grids": diced, "reused_grids": reused,
    });
    *lock(&shared.status) = status.to_string();
    shared.send_text(&status);
    !cancelled
}

/// A render whose buckets go to the pages as they finish.
struct LiveRender {
    shared: Arc<Shared>,
    generation: u32,
    /// The edit that asked for the render (or its start).
    since: Instant,
    /// From then to the first finished bucket.
    first_bucket: OnceLock<Duration>,
    last_report: Mutex<Instant>,
}

impl std::fmt::Debug for LiveRender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LiveRender({})", self.generation)
    }
}

impl Progress for LiveRender {
    fn report(&self, done: usize, total: usize) {
        // A few progress messages a second are enough to read.
        let mut last = lock(&self.last_report);
        if done < total && last.elapsed() < Duration::from_millis(100) {
            return;
        }
        *last = Instant::now();
        let text = format!("rendering: {done} of {total} buckets");
        self.shared.send_text(&json!({"type": "progress", "generation": self.generation, "done": done, "total": total, "text": text}));
    }

    fn bucket(&self, b: &FinishedBucket) {
        self.first_bucket.get_or_init(|| self.since.elapsed());
        let (Some(image), Some(&channels)) = (b.images.first(), b.channels.first()) else { return };
        let height = (pixel_count(image) / (channels.max(1) * b.image_width.max(1) as usize)) as u32;
        let message = {
            let mut picture = lock(&self.shared.picture);
            if picture.width != b.image_width || picture.height != height {
                *picture = Picture {
                    width: b.image_width,
                    height,
                    rgba: vec![0; (b.image_width * height * 4) as usize],
                };
            }
            for y in b.y..b.y + b.height {
                for x in b.x..b.x + b.width {
                    let k = (y * b.image_width + x) as usize;
                    let rgba = preview_pixel(image, k * channels, channels);
                    picture.rgba[k * 4..k * 4 + 4].copy_from_slice(&rgba);
                }
            }
            bucket_message(
                self.generation,
                picture.width,
                height,
                [b.x, b.y, b.width, b.height],
                &picture.rgba,
            )
        };
        let _ = self.shared.events.send(Event::Pixels(Arc::new(message)));
    }

    fn cancelled(&self) -> bool {
        self.shared.cancel.load(Ordering::SeqCst)
    }
}

fn pixel_count(image: &PixelData) -> usize {
    match image {
        PixelData::U8(v) => v.len(),
        PixelData::U16(v) => v.len(),
        PixelData::F32(v) => v.len(),
    }
}

/// The pixel whose first channel is at `k` as the canvas shows it: the
/// first three channels (premultiplied colour: so over black), or one as
/// grey; 8-bit values as stored, wider ones scaled to 8 bits.
fn preview_pixel(image: &PixelData, k: usize, channels: usize) -> [u8; 4] {
    let value = |c: usize| -> u8 {
        let c = if channels >= 3 { c } else { 0 };
        match image {
            PixelData::U8(v) => v[k + c],
            PixelData::U16(v) => ((v[k + c] as u32 * 255 + 32767) / 65535) as u8,
            PixelData::F32(v) => (v[k + c].clamp(0.0, 1.0) * 255.0).round() as u8,
        }
    };
    [value(0), value(1), value(2), 255]
}
