//! Writes the posture figure of a standing adult (1.75 m, 75 kg, right rigid AFO at 5 deg,
//! 10 mm heel lift left) so that its look can be checked in a browser:
//!
//! ```sh
//! cargo run -p motus-render --example posture_figure -- /tmp/posture.svg
//! chromium --headless --screenshot=/tmp/posture.png --window-size=1280,1010 file:///tmp/posture.svg
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> std::io::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "posture_figure.svg".to_owned());
    // `-- FILE crouch` draws a crouched stance instead, to check the layout on a bent figure.
    let scene = if std::env::args().nth(2).as_deref() == Some("crouch") {
        common::crouched_adult()
    } else {
        common::standing_adult()
    };
    if let Err(e) = scene.validate() {
        eprintln!("scene problem: {e}");
    }
    std::fs::write(&path, motus_render::posture::posture_svg(&scene))?;
    std::fs::write(
        format!("{path}.json"),
        serde_json::to_string_pretty(&scene).expect("scene serializes"),
    )?;
    eprintln!("wrote {path} (and the scene as {path}.json)");
    Ok(())
}
