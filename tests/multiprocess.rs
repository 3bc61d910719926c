//! Several processes on one PostgreSQL database: 2 API processes (`serve --workers 0`) and 3
//! worker processes (`motus worker`), posture jobs submitted through both APIs while workers
//! are killed with SIGKILL at random moments and restarted. Checked from each job's events:
//! every job ends exactly once (one terminal event, by the attempt that claimed it last) with a
//! valid result, none is lost, and no job is ever held by two attempts at once (each claim
//! after the first follows the re-queue of the previous one: a lease is taken over only once
//! it expired and was given back to the queue).
//!
//! Ignored, with the reason, when the binary was built without `MOTUS_TEST_DATABASE_URL`
//! (see `build.rs`). `MOTUS_MP_JOBS` changes the number of jobs (default 500).

mod common;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use common::{Server, Worker};
use serde_json::json;

/// Lease of the test's processes: a killed worker's job runs again about this long after.
const LEASE_S: &str = "2";

/// A small deterministic generator (xorshift), so that a failing run can be repeated from the
/// printed seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

#[test]
#[cfg_attr(
    not(motus_pg),
    ignore = "needs PostgreSQL: build and run with MOTUS_TEST_DATABASE_URL set (bash .ci/test does)"
)]
fn api_and_worker_processes_share_the_queue_through_sigkills() {
    let url = common::fresh_postgres_database().expect(
        "this test binary was built with MOTUS_TEST_DATABASE_URL set; it must be set when it runs",
    );
    let n: usize = std::env::var("MOTUS_MP_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500);
    let api_args = ["--workers", "0", "--job-lease-s", LEASE_S];
    let api1 = Server::start_with(common::dir_on(&url, "mp-api1"), &api_args);
    let api2 = Server::start_with(common::dir_on(&url, "mp-api2"), &api_args);
    let token = api1.admin.clone();
    // The second API process serves the same organization's data.
    assert_eq!(
        api2.get("/api/v1/session", &token).status,
        200,
        "a token made through one API process is valid on the other"
    );
    let workers: Vec<Arc<Mutex<Worker>>> = (0..3)
        .map(|i| {
            Arc::new(Mutex::new(Worker::start(
                LEASE_S,
                &common::dir_on(&url, &format!("mp-worker{i}")),
            )))
        })
        .collect();

    // Random SIGKILLs of the workers (one every 2 to 5 s), each restarted after a pause of up
    // to 0.5 s, while the first four fifths of the jobs run.
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
        | 1;
    eprintln!("multi-process test: {n} jobs, kill seed {seed}");
    let stop = Arc::new(AtomicBool::new(false));
    let kills = Arc::new(AtomicUsize::new(0));
    let killer = {
        let (workers, stop, kills) = (workers.clone(), stop.clone(), kills.clone());
        std::thread::spawn(move || {
            let mut rng = Rng(seed);
            while !stop.load(Ordering::SeqCst) {
                // Every 0.5-2 s: with 16-start jobs (about 0.1-0.3 s each) the queue of 500
                // drains in tens of seconds, so a run sees a dozen kills, most of them of a
                // worker in the middle of a job. (One-start jobs took 0.5 s while the default
                // posture stood on a saddle; at 10 ms the queue drained before a third kill.)
                std::thread::sleep(Duration::from_millis(500 + rng.below(1500)));
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                let w = &workers[rng.below(workers.len() as u64) as usize];
                let mut w = w.lock().unwrap();
                w.kill9();
                kills.fetch_add(1, Ordering::SeqCst);
                std::thread::sleep(Duration::from_millis(rng.below(500)));
                *w = Worker::start(LEASE_S, &w.dir.clone());
            }
        })
    };

    // Submissions alternate between the two APIs, from two threads.
    let apis = [&api1, &api2];
    let ids: Vec<i64> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|t| {
                let api = apis[t];
                let token = &token;
                scope.spawn(move || {
                    (0..n)
                        .filter(|i| i % 2 == t)
                        .map(|i| {
                            // Each job a different body (mass varies) so that results differ.
                            let mut input = common::assessment();
                            input["anthropometry"]["mass_kg"] = json!(60.0 + (i % 40) as f64);
                            let r = api.post(
                                "/api/v1/jobs",
                                token,
                                &json!({"kind": "posture", "input": input,
                                        "options": {"starts": 16}}),
                            );
                            assert_eq!(r.status, 202, "{}", r.text);
                            r.json()["id"].as_i64().unwrap()
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(ids.len(), n);

    // Wait for the queue to drain (through either API), the killer still at work for the
    // first part of it.
    let t0 = Instant::now();
    let deadline = Duration::from_secs(900);
    let mut stopped_killing = false;
    loop {
        let r = api2
            .get("/api/v1/jobs?status=queued&limit=1", &token)
            .json();
        let queued = r["total"].as_i64().unwrap();
        let running = api1
            .get("/api/v1/jobs?status=running&limit=1", &token)
            .json()["total"]
            .as_i64()
            .unwrap();
        if !stopped_killing && queued < (n as i64) / 5 {
            stop.store(true, Ordering::SeqCst);
            stopped_killing = true;
        }
        if queued == 0 && running == 0 {
            break;
        }
        assert!(
            t0.elapsed() < deadline,
            "{queued} queued, {running} running after {deadline:?}"
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    stop.store(true, Ordering::SeqCst);
    killer.join().unwrap();
    let elapsed = t0.elapsed();

    // Every job, from its events.
    let mut by_status: HashMap<String, usize> = HashMap::new();
    let (mut claims, mut requeues) = (0usize, 0usize);
    let mut by_attempts: HashMap<u64, usize> = HashMap::new();
    for (k, &id) in ids.iter().enumerate() {
        let api = apis[k % 2];
        let j = api.get(&format!("/api/v1/jobs/{id}"), &token).json();
        let status = j["status"].as_str().unwrap().to_string();
        let events: Vec<(String, i64, String)> = j["history"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["event"].as_str().unwrap().to_string(),
                    e["attempt"].as_i64().unwrap(),
                    e["at"].as_str().unwrap().to_string(),
                )
            })
            .collect();
        // submitted, then (claimed k, requeued k)*, claimed m, <terminal> m.
        assert_eq!(events[0].0, "submitted", "job {id}: {events:?}");
        let terminal: Vec<_> = events
            .iter()
            .filter(|e| !matches!(e.0.as_str(), "submitted" | "claimed" | "requeued"))
            .collect();
        assert_eq!(
            terminal.len(),
            1,
            "job {id} did not end exactly once: {events:?}"
        );
        assert_eq!(
            events.last().unwrap().0,
            status,
            "job {id}: the terminal event is the last: {events:?}"
        );
        let mut expected_attempt = 1;
        let mut held = false;
        let mut last_at = events[0].2.clone();
        for (event, attempt, at) in &events[1..] {
            assert!(
                *at >= last_at,
                "job {id}: events out of time order: {events:?}"
            );
            last_at = at.clone();
            match event.as_str() {
                "claimed" => {
                    assert!(
                        !held,
                        "job {id} claimed while held by attempt {}: {events:?}",
                        expected_attempt - 1
                    );
                    assert_eq!(*attempt, expected_attempt, "job {id}: {events:?}");
                    held = true;
                    expected_attempt += 1;
                    claims += 1;
                }
                _ => {
                    assert!(held, "job {id}: {event} without a claim: {events:?}");
                    assert_eq!(*attempt, expected_attempt - 1, "job {id}: {events:?}");
                    held = false;
                    requeues += usize::from(event == "requeued");
                }
            }
        }
        assert_eq!(j["attempts"], expected_attempt - 1, "job {id}: {j}");
        *by_attempts
            .entry(j["attempts"].as_u64().unwrap())
            .or_default() += 1;
        if status == "succeeded" {
            let result = &j["result"];
            assert!(
                result.is_object(),
                "job {id} succeeded without a result: {j}"
            );
            let cost = result["cost"].as_f64();
            assert!(
                cost.is_some_and(|c| c.is_finite() && c >= 0.0),
                "job {id}: result without a finite cost: {result}"
            );
        }
        if status == "failed" {
            let reason = j["reason"].as_str().unwrap_or_default();
            assert!(
                reason.contains("claimed 3 times"),
                "job {id} failed for another reason than being killed with its worker at each of its claims: {j}"
            );
        }
        *by_status.entry(status).or_default() += 1;
    }
    let kills = kills.load(Ordering::SeqCst);
    eprintln!(
        "multi-process test: {n} jobs in {:.1} s; statuses {by_status:?}; {claims} claims, \
         {requeues} re-queued after a kill, {kills} worker SIGKILLs; jobs by attempts {by_attempts:?}",
        elapsed.as_secs_f64()
    );
    // Posture jobs on this valid body all succeed; a job failed by MAX_CLAIMS would have been
    // killed with its worker three times in a row.
    let failed_by_claims = by_status.get("failed").copied().unwrap_or(0);
    assert_eq!(
        by_status.get("succeeded").copied().unwrap_or(0) + failed_by_claims,
        n,
        "{by_status:?}"
    );
    assert!(kills >= 3, "the killer killed {kills} workers only");
    assert!(
        requeues >= 1,
        "no job was re-queued: the kills hit idle workers only"
    );
    for w in &workers {
        let w = w.lock().unwrap();
        assert!(
            !w.log.lock().unwrap().contains("panic"),
            "{}",
            w.log.lock().unwrap()
        );
    }
}

/// `LISTEN`/`NOTIFY` between processes: an API process without workers and a worker process.
/// A job submitted through the API is claimed by the idle worker well before its fallback
/// poll (10 s) would find it, and the API's event stream carries the worker's `progress`
/// events (which only notifications bring to another process) and the final status. A cancel
/// through the API stops the job running in the worker.
#[test]
#[cfg_attr(
    not(motus_pg),
    ignore = "needs PostgreSQL: build and run with MOTUS_TEST_DATABASE_URL set (bash .ci/test does)"
)]
fn job_changes_reach_other_processes_through_notifications() {
    use std::io::{BufRead, BufReader, Write};
    let url = common::fresh_postgres_database().expect(
        "this test binary was built with MOTUS_TEST_DATABASE_URL set; it must be set when it runs",
    );
    let api = Server::start_with(common::dir_on(&url, "nt-api"), &["--workers", "0"]);
    let worker_dir = common::dir_on(&url, "nt-worker");
    let mut w = common::motus_cmd(&worker_dir)
        .args(["--diagnostics", "--workers", "1", "worker"])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Let the idle worker's first poll pass, so that only a wake-up can be quick.
    std::thread::sleep(Duration::from_secs(3));
    let mut wake_ms = Vec::new();
    for _ in 0..3 {
        let r = api.post(
            "/api/v1/jobs",
            &api.admin,
            &json!({"kind": "diagnostic", "input": {"steps": 1}}),
        );
        assert_eq!(r.status, 202, "{}", r.text);
        let id = r.json()["id"].as_i64().unwrap();
        let t0 = Instant::now();
        let j = api.wait_job(&api.admin, id, Duration::from_secs(30));
        assert_eq!(j["status"], "succeeded", "{j}");
        wake_ms.push(t0.elapsed().as_millis());
        std::thread::sleep(Duration::from_millis(1500));
    }
    assert!(
        wake_ms.iter().all(|&ms| ms < 5000),
        "jobs waited for the fallback poll, not a notification: {wake_ms:?} ms"
    );

    // The event stream of a job running in the worker, served by the API process.
    let r = api.post(
        "/api/v1/jobs",
        &api.admin,
        &json!({"kind": "diagnostic", "input": {"steps": 40, "step_ms": 50}}),
    );
    let id = r.json()["id"].as_i64().unwrap();
    let addr = api.base.trim_start_matches("http://").to_string();
    let mut tcp = std::net::TcpStream::connect(&addr).unwrap();
    tcp.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(
        tcp,
        "GET /api/v1/jobs/{id}/events HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {}\r\n\
         Connection: close\r\n\r\n",
        api.admin
    )
    .unwrap();
    let mut progress_events = 0;
    let mut last_status = String::new();
    let mut reader = BufReader::new(tcp);
    let mut line = String::new();
    let mut event = String::new();
    while reader.read_line(&mut line).unwrap_or(0) > 0 {
        let l = line.trim_end().to_string();
        line.clear();
        if let Some(e) = l.strip_prefix("event: ") {
            event = e.to_string();
        } else if let Some(data) = l.strip_prefix("data: ") {
            if event == "progress" {
                progress_events += 1;
            } else if event == "status"
                && let Ok(v) = serde_json::from_str::<serde_json::Value>(data)
            {
                last_status = v["status"].as_str().unwrap_or_default().to_string();
                if last_status == "succeeded" {
                    break;
                }
            }
        }
    }
    assert_eq!(last_status, "succeeded");
    assert!(
        progress_events >= 2,
        "{progress_events} progress events reached the API process"
    );

    // A cancel through the API stops the job in the worker.
    let r = api.post(
        "/api/v1/jobs",
        &api.admin,
        &json!({"kind": "diagnostic", "input": {"steps": 2000, "step_ms": 10}}),
    );
    let id = r.json()["id"].as_i64().unwrap();
    let t0 = Instant::now();
    while api.get(&format!("/api/v1/jobs/{id}"), &api.admin).json()["status"] != "running" {
        assert!(t0.elapsed() < Duration::from_secs(20), "never ran");
        std::thread::sleep(Duration::from_millis(20));
    }
    let r = api.call(
        "DELETE",
        &format!("/api/v1/jobs/{id}"),
        Some(&api.admin),
        None,
    );
    assert!(r.status < 300, "{}", r.text);
    let j = api.wait_job(&api.admin, id, Duration::from_secs(10));
    assert_eq!(j["status"], "cancelled", "{j}");
    let _ = w.kill();
    let _ = w.wait();
}
