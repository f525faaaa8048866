//! The page around the canvas: `<body data-frames="N">` (frames drawn so far), and every
//! failure shown as a message over the page and in `<body data-error>`, so neither a person
//! nor a test sees a blank canvas or a panic only the console knows about.

use wasm_bindgen::{JsCast as _, JsValue};

/// The canvas eframe draws into (`index.html`).
const CANVAS_ID: &str = "proxygi_canvas";
/// The element failures are written into (`index.html`).
const MESSAGE_ID: &str = "proxygi_message";

fn document() -> Option<web_sys::Document> {
    web_sys::window()?.document()
}

fn body() -> Option<web_sys::HtmlElement> {
    document()?.body()
}

/// The page's canvas.
///
/// # Errors
/// When the page has none (a broken `index.html`).
pub fn canvas() -> Result<web_sys::HtmlCanvasElement, String> {
    document()
        .and_then(|d| d.get_element_by_id(CANVAS_ID))
        .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        .ok_or_else(|| format!("the page has no <canvas id=\"{CANVAS_ID}\">"))
}

/// The value of the URL's query parameter `name`.
pub fn query(name: &str) -> Option<String> {
    let search = web_sys::window()?.location().search().ok()?;
    web_sys::UrlSearchParams::new_with_str(&search).ok()?.get(name)
}

/// Records that `frames` frames were drawn.
pub fn set_frames(frames: u64) {
    if let Some(body) = body() {
        // Setting an attribute on the body cannot fail.
        let _ = body.set_attribute("data-frames", &frames.to_string());
    }
}

/// Sets `<body data-NAME="value">`.
pub fn set_data(name: &str, value: &str) {
    if let Some(body) = body() {
        let _ = body.set_attribute(&format!("data-{name}"), value);
    }
}

/// Removes `<body data-NAME>`.
pub fn remove_data(name: &str) {
    if let Some(body) = body() {
        let _ = body.remove_attribute(&format!("data-{name}"));
    }
}

/// Shows `message` over the page, in `data-error` and on the console. The first error
/// stays in `data-error`; later ones are added to the message.
pub fn error(message: &str) {
    web_sys::console::error_1(&JsValue::from_str(message));
    let Some(body) = body() else { return };
    if !body.has_attribute("data-error") {
        let _ = body.set_attribute("data-error", message);
    }
    if let Some(element) = document().and_then(|d| d.get_element_by_id(MESSAGE_ID)) {
        let shown = element.text_content().unwrap_or_default();
        let text = if shown.is_empty() { message.to_owned() } else { format!("{shown}\n{message}") };
        element.set_text_content(Some(&text));
        let _ = element.set_attribute("style", "display: block");
    }
}

/// [`error`] for failures that leave nothing to draw: the canvas is hidden too.
pub fn fatal(message: &str) {
    error(message);
    if let Ok(canvas) = canvas() {
        let _ = canvas.set_attribute("style", "display: none");
    }
}

/// Puts panics on the page (before eframe's runner adds its own hook, which logs them and
/// then calls this one).
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| fatal(&format!("proxygi panicked: {info}"))));
}

/// Shows GPU errors no error scope caught (in the browser the passes use none: see
/// `proxygi_passes::error::scoped`), and the loss of the device, on the page.
pub fn install_gpu_error_handler(device: &wgpu::Device) {
    device.on_uncaptured_error(std::sync::Arc::new(|err: wgpu::Error| error(&format!("GPU error: {err}"))));
    device.set_device_lost_callback(|reason, message| {
        fatal(&format!("the GPU device was lost ({reason:?}): {message}"));
    });
}

/// A JavaScript exception or value as text.
pub fn describe_js(value: &JsValue) -> String {
    value
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| value.as_string())
        .unwrap_or_else(|| format!("{value:?}"))
}
