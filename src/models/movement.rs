//! The glue every movement model shares (issue 13 items 5-6): a sport model is one file that
//! implements [`MovementModel`] (its input with documented defaults and ranges, and how that
//! input becomes a multibody model and an optimal-control problem); [`Movement`] turns it into
//! a service [`Model`]: validation against the published schema, the solve with progress and
//! cancellation, the typed outcome, the result (`motus_movement::MovementResult`, the one
//! output contract), its quantities, the figure (`motus_render::movement`) and the CSV and
//! `.mot` downloads (`motus_movement::export`).

use serde::Deserialize;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;
use utoipa::ToSchema;

use super::{
    ArtifactSpec, FieldError, JobControl, Model, Outcome, Parsed, Quantity, RunError, StopReason,
    parse_field, schema,
};
use motus_movement::problem::Problem;
use motus_movement::{Method, Multibody};
use motus_nlp::{Settings, Status};

/// One movement model: what differs from one sport model to the next.
pub trait MovementModel: Send + Sync + 'static {
    /// The job input: a flat object of numbers whose `Default` is the model's documented
    /// defaults and whose schema (`minimum`, `maximum`, doc comments) is what the service
    /// publishes and enforces.
    type Input: DeserializeOwned + Serialize + Default + ToSchema + Send + 'static;
    /// The multibody model the problem is posed on.
    type Body: Multibody + Send + 'static;

    /// The job kind (`two_link`, `high_kick`, ...).
    fn kind(&self) -> &'static str;
    /// One sentence for `GET /api/v1/models`.
    fn description(&self) -> &'static str;
    /// Checks between fields that the schema's ranges cannot express (e.g. a minimum duration
    /// above its maximum); every problem at once, fields named as in the input.
    fn check(&self, input: &Self::Input) -> Vec<FieldError>;
    /// The model and the problem of an input that passed the checks.
    fn build(&self, input: &Self::Input) -> (Self::Body, Problem);
}

/// A [`MovementModel`] served as a [`Model`].
pub struct Movement<M>(pub M);

/// Job options of every movement model.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Options {
    /// `weak_form` (the thesis's temporal finite elements, default) or `trapezoidal`
    /// (collocation, the independent cross-check).
    #[serde(default)]
    transcription: Option<String>,
    /// Most SQP iterations, 1 to 2000 (default: the solver's).
    #[serde(default)]
    max_iterations: Option<u32>,
}

fn method_and_settings(opts: &Value) -> Result<(Method, Settings), FieldError> {
    let o: Options = parse_field(opts).map_err(|e| e.prefixed("options"))?;
    let method = match o.transcription.as_deref() {
        None | Some("weak_form") => Method::weak(),
        Some("trapezoidal") => Method::Trapezoidal,
        Some(other) => {
            return Err(FieldError::new(
                "options.transcription",
                format!("must be weak_form or trapezoidal, got '{other}'"),
            ));
        }
    };
    let mut settings = Settings::default();
    if let Some(n) = o.max_iterations {
        if !(1..=2000).contains(&n) {
            return Err(FieldError::new(
                "options.max_iterations",
                format!("must be between 1 and 2000, got {n}"),
            ));
        }
        settings.max_iterations = n as usize;
    }
    Ok((method, settings))
}

/// What `validate` hands `run`.
struct Job<B> {
    body: B,
    problem: Problem,
    method: Method,
    settings: Settings,
}

impl<M: MovementModel> Movement<M> {
    fn input_problems_of(&self, input: &Value) -> Result<M::Input, Vec<FieldError>> {
        let problems = schema::problems(&self.input_schema(), input);
        if !problems.is_empty() {
            return Err(problems);
        }
        let parsed: M::Input = parse_field(input).map_err(|e| vec![e])?;
        let cross = self.0.check(&parsed);
        if !cross.is_empty() {
            return Err(cross);
        }
        Ok(parsed)
    }
}

/// The status of an unsolved or infeasible result, in words for the job's reason.
fn reason(status: Status, message: &str) -> String {
    let what = match status {
        Status::Infeasible => "no movement satisfies the constraints",
        _ => "the solver stopped without a movement",
    };
    if message.is_empty() {
        format!("{what} ({})", status.as_str())
    } else {
        format!("{what} ({}): {message}", status.as_str())
    }
}

impl<M: MovementModel> Model for Movement<M> {
    fn kind(&self) -> &'static str {
        self.0.kind()
    }

    fn description(&self) -> &'static str {
        self.0.description()
    }

    fn output(&self) -> Option<&'static str> {
        Some("movement")
    }

    fn validate(&self, input: &Value, options: &Value) -> Result<Parsed, FieldError> {
        let parsed = self.input_problems_of(input).map_err(|mut p| p.remove(0))?;
        let (method, settings) = method_and_settings(options)?;
        let (body, problem) = self.0.build(&parsed);
        // The problem's own limits (a model built from valid inputs should pass them; if not,
        // the job is refused naming the problem's field rather than failing later).
        problem
            .validate(&body)
            .map_err(|e| FieldError::new(e.field, format!("must be {}", e.limit)))?;
        Ok(Parsed::new(Job {
            body,
            problem,
            method,
            settings,
        }))
    }

    fn input_problems(&self, input: &Value) -> Vec<FieldError> {
        self.input_problems_of(input).err().unwrap_or_default()
    }

    fn input_schema(&self) -> Value {
        schema::with_defaults::<M::Input>()
    }

    fn run(&self, parsed: Parsed, ctl: &JobControl) -> Result<Outcome, RunError> {
        let job: Job<M::Body> = parsed.take()?;
        let mut settings = job.settings;
        settings.cancel = Some(ctl.cancel_flag());
        settings.time_limit_seconds = Some(ctl.remaining().as_secs_f64());
        let mut on_iteration = |it: &motus_nlp::Iteration| {
            ctl.report(
                it.iteration as u64,
                Some(it.objective),
                Some(it.primal_infeasibility),
            );
            ctl.should_stop().is_none()
        };
        let solved = motus_movement::solve(
            &job.body,
            &job.problem,
            job.method,
            &settings,
            None,
            &mut on_iteration,
        )
        .map_err(|e| RunError::Failed(e.to_string()))?;
        let status = solved.solution.status;
        let message = solved.result.message.clone();
        let result =
            serde_json::to_value(&solved.result).map_err(|e| RunError::Failed(e.to_string()))?;
        match status {
            Status::Optimal | Status::Acceptable => Ok(Outcome::Succeeded { result }),
            Status::Infeasible => Ok(Outcome::Infeasible {
                result,
                reason: reason(status, &message),
            }),
            Status::Cancelled => Err(RunError::Stopped(match ctl.should_stop() {
                Some(r) => r,
                None => StopReason::Cancelled,
            })),
            Status::TimeLimit => Err(RunError::Stopped(StopReason::TimeLimit)),
            Status::IterationLimit | Status::NumericalFailure | Status::SaddlePoint => {
                Ok(Outcome::Unsolved {
                    result,
                    reason: reason(status, &message),
                })
            }
        }
    }

    fn quantities(&self, result: &Value) -> Vec<Quantity> {
        quantities(result)
    }

    fn figure_svg(&self, _input: &Value, result: &Value, header: Option<&str>) -> Option<String> {
        Some(motus_render::movement::movement_svg_from_result(
            result, header,
        ))
    }

    fn artifacts(&self) -> &'static [ArtifactSpec] {
        &[
            ArtifactSpec {
                name: "nodes.csv",
                content_type: "text/csv; charset=utf-8",
            },
            ArtifactSpec {
                name: "movement.mot",
                content_type: "text/plain; charset=utf-8",
            },
        ]
    }

    fn artifact(&self, name: &str, _input: &Value, result: &Value) -> Option<Vec<u8>> {
        let text = match name {
            "nodes.csv" => super::movement_files::csv(result)?,
            "movement.mot" => super::movement_files::mot(result, self.kind())?,
            _ => return None,
        };
        Some(text.into_bytes())
    }
}

fn finite(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// The quantities of any movement result (only a solved one has them): the cost, the total
/// duration and each phase's, the highest centre of mass, the centre of mass's forward travel
/// and the largest equations-of-motion defect, read from the result's own numbers.
pub fn quantities(result: &Value) -> Vec<Quantity> {
    let (Some(cost), Some(nodes), Some(phases)) = (
        result.get("cost").and_then(finite),
        result.get("nodes").and_then(Value::as_array),
        result.get("phases").and_then(Value::as_array),
    ) else {
        return Vec::new();
    };
    let q = |key: &str, label: &str, unit: &str, panel: &str, value: f64| Quantity {
        key: key.into(),
        label: label.into(),
        unit: unit.into(),
        panel: panel.into(),
        value,
    };
    let mut out = vec![q("cost", "Cost", "", "Cost", cost)];
    let durations: Vec<(String, f64)> = phases
        .iter()
        .filter_map(|p| Some((p["name"].as_str()?.to_string(), finite(&p["duration_s"])?)))
        .collect();
    if durations.len() == phases.len() {
        out.push(q(
            "duration_s",
            "Duration",
            "s",
            "Duration",
            durations.iter().map(|d| d.1).sum(),
        ));
        for (name, d) in durations {
            out.push(q(
                &format!("{name}_duration_s"),
                &format!("Duration of {name}"),
                "s",
                "Duration",
                d,
            ));
        }
    }
    let com: Vec<[f64; 2]> = nodes
        .iter()
        .filter_map(|n| {
            Some([
                finite(&n["com_position"][0])?,
                finite(&n["com_position"][1])?,
            ])
        })
        .collect();
    if com.len() == nodes.len() && !com.is_empty() {
        let top = com.iter().map(|c| c[1]).fold(f64::NEG_INFINITY, f64::max);
        out.push(q(
            "com_height_max_m",
            "Highest centre of mass",
            "m",
            "Centre of mass",
            top,
        ));
        out.push(q(
            "com_travel_m",
            "Centre of mass forward travel",
            "m",
            "Centre of mass",
            com[com.len() - 1][0] - com[0][0],
        ));
    }
    if let Some(d) = result
        .pointer("/defect/equations_of_motion")
        .and_then(finite)
    {
        out.push(q(
            "eom_defect",
            "Largest equations-of-motion defect (N or N m)",
            "",
            "",
            d,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::movement_output::MovementOutput;
    use crate::models::pendulum::PendulumSwingUp;
    use serde_json::json;
    use std::time::Duration;

    fn solve(m: &dyn Model, input: Value, options: Value) -> Outcome {
        let parsed = m.validate(&input, &options).expect("valid input");
        m.run(parsed, &JobControl::new(Duration::from_secs(120)))
            .expect("a finished solve")
    }

    /// The pendulum swing-up solved through the model contract: the result follows the
    /// documented output contract (unknown fields refused), reaches the input's final angle at
    /// rest (degrees in, radians out), and its quantities, files and figure are the result's
    /// own numbers.
    #[test]
    fn pendulum_result_follows_the_contract_and_its_quantities_are_its_own() {
        let m = Movement(PendulumSwingUp);
        let Outcome::Succeeded { result } = solve(
            &m,
            json!({"final_angle_deg": 150, "elements": 12, "duration_s": 1.5}),
            json!({}),
        ) else {
            panic!("the pendulum swing-up does not solve")
        };
        let out: MovementOutput =
            serde_json::from_value(result.clone()).expect("result follows MovementOutput");
        let nodes = out.nodes.as_ref().unwrap();
        let last = nodes.last().unwrap();
        assert!(
            (last.q[0] - 150f64.to_radians()).abs() < 1e-6,
            "{}",
            last.q[0]
        );
        assert!(last.qdot[0].abs() < 1e-6 && nodes[0].q[0].abs() < 1e-6);
        assert!((last.t - 1.5).abs() < 1e-9);
        let q = m.quantities(&result);
        let get = |k: &str| q.iter().find(|x| x.key == k).map(|x| x.value);
        assert_eq!(get("cost"), out.cost);
        assert!((get("duration_s").unwrap() - 1.5).abs() < 1e-9);
        let top = nodes
            .iter()
            .map(|n| n.com_position[1])
            .fold(f64::MIN, f64::max);
        assert_eq!(get("com_height_max_m"), Some(top));
        // The rod's centre of mass at 150 deg is 0.5 cos(30 deg) m above the pin.
        assert!((top - 0.5 * 30f64.to_radians().cos()).abs() < 1e-6, "{top}");
        let csv = String::from_utf8(m.artifact("nodes.csv", &json!({}), &result).unwrap()).unwrap();
        assert_eq!(csv.lines().count(), nodes.len() + 1);
        let svg = m.figure_svg(&json!({}), &result, None).unwrap();
        assert_eq!(
            svg.matches("class=\"frame\"").count(),
            motus_render::movement::FRAMES
        );
    }

    /// An unsolved solve (two iterations allowed) is `Unsolved`: the result keeps the solver
    /// report and carries no movement, no quantity, no file; its figure says so.
    #[test]
    fn unsolved_result_carries_no_numbers_of_a_movement() {
        let m = Movement(PendulumSwingUp);
        let Outcome::Unsolved { result, reason } =
            solve(&m, json!({}), json!({"max_iterations": 2}))
        else {
            panic!("two iterations solved the swing-up")
        };
        assert!(reason.contains("iteration_limit"), "{reason}");
        let out: MovementOutput = serde_json::from_value(result.clone()).unwrap();
        assert!(out.nodes.is_none() && out.cost.is_none() && out.phases.is_none());
        assert_eq!(out.solver.iterations, 2);
        assert!(m.quantities(&result).is_empty());
        assert!(m.artifact("nodes.csv", &json!({}), &result).is_none());
        assert!(m.artifact("movement.mot", &json!({}), &result).is_none());
        let svg = m.figure_svg(&json!({}), &result, None).unwrap();
        assert!(svg.contains("No movement found") && !svg.contains("class=\"segment\""));
    }
}
