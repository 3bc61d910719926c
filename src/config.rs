//! Service configuration: command-line flags, each with a `MOTUS_*` environment variable.

use std::path::PathBuf;

use clap::Args;

#[derive(Debug, Clone, Args)]
pub struct Config {
    /// Address to listen on (`127.0.0.1:0` picks a free port).
    #[arg(
        long,
        env = "MOTUS_BIND",
        default_value = "127.0.0.1:8080",
        global = true
    )]
    pub bind: String,

    /// Directory for the database and the first-start admin token.
    #[arg(long, env = "MOTUS_DATA_DIR", default_value = "./data", global = true)]
    pub data_dir: PathBuf,

    /// Database URL [default: sqlite://<data dir>/motus.db].
    #[arg(long, env = "MOTUS_DATABASE_URL", global = true)]
    pub database_url: Option<String>,

    /// Number of job workers (solves running at once) [default: number of cores].
    #[arg(long, env = "MOTUS_WORKERS", global = true, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub workers: Option<u16>,

    /// Maximum (and default) wall-clock time of one job, in seconds.
    #[arg(long, env = "MOTUS_JOB_TIME_LIMIT_S", default_value_t = 300.0, global = true, value_parser = parse_time_limit)]
    pub job_time_limit_s: f64,

    /// Log filter (tracing `EnvFilter` syntax: `info`, `motus=debug,tower_http=info`, ...).
    #[arg(long, env = "MOTUS_LOG", default_value = "info", global = true)]
    pub log: String,

    /// Directory of the browser interface's static files.
    #[arg(
        long,
        env = "MOTUS_STATIC_DIR",
        default_value = "static",
        global = true
    )]
    pub static_dir: PathBuf,

    /// Largest accepted request body, in bytes.
    #[arg(long, env = "MOTUS_MAX_BODY_BYTES", default_value_t = 1 << 20, global = true)]
    pub max_body_bytes: usize,

    /// Also register the `diagnostic` job kind (a synthetic sleeping workload for tests).
    #[arg(long, env = "MOTUS_DIAGNOSTICS", global = true)]
    pub diagnostics: bool,
}

fn parse_time_limit(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(v)
    } else {
        Err("must be greater than 0 and at most 86400 seconds".into())
    }
}

impl Config {
    pub fn database_url(&self) -> String {
        match &self.database_url {
            Some(u) => u.clone(),
            None => format!("sqlite://{}", self.data_dir.join("motus.db").display()),
        }
    }

    pub fn worker_count(&self) -> usize {
        self.workers.map(usize::from).unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
    }

    pub fn registry(&self) -> crate::models::Registry {
        let r = crate::models::Registry::builtin();
        if self.diagnostics {
            r.with_diagnostics()
        } else {
            r
        }
    }
}
