//! Solves one assessment and prints the result JSON:
//! `cargo run -p motus-posture --example posture [-- FILE.json]` (default: a 75 kg, 1.78 m adult).

use motus_posture::{Assessment, Control, SolveOptions, solve};

fn main() {
    let assessment = match std::env::args().nth(1) {
        Some(path) => {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
        }
        None => Assessment::typical_adult(75.0, 1.78),
    };
    match solve(
        &assessment,
        &SolveOptions::default(),
        &mut Control::default(),
    ) {
        Ok(result) => println!(
            "{}",
            serde_json::to_string_pretty(&result).expect("serializable")
        ),
        Err(e) => eprintln!("invalid assessment: {e}"),
    }
}
