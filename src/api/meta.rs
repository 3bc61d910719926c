//! `GET /api/v1/models`, `GET /api/v1/session`, `GET /api/v1/audit`.

use axum::Json;
use axum::extract::State;
use serde::Serialize;
use utoipa::{IntoParams, ToSchema};

use super::ApiContext;
use super::error::{ErrorBody, Result};
use super::extract::{Params, require_admin};
use crate::store::audit::AuditEntry;
use crate::store::tokens::{Principal, Role};

/// A model the server can run.
#[derive(Serialize, ToSchema)]
#[schema(example = json!({"kind": "posture", "description": "3D standing posture", "artifacts": ["posture.mot"]}))]
pub struct ModelInfo {
    pub kind: String,
    pub description: String,
    /// Files served at `GET /api/v1/jobs/{id}/{artifact}` for a finished job of this kind.
    pub artifacts: Vec<String>,
    /// The output contract its results follow when shared by several models (`movement`:
    /// DESIGN.md "The movement models"), `null` for a model with its own result (posture).
    pub output: Option<String>,
}

/// One model with the names of its result's quantities.
#[derive(Serialize, ToSchema)]
#[schema(example = json!({"kind": "posture", "description": "3D standing posture", "artifacts": ["posture.mot"],
    "names": {"clinical_angles": [{"key": "knee_flexion", "label": "Knee flexion", "unit": "deg", "positive": "flexion +", "bilateral": true, "plane": "sagittal"}]}}))]
pub struct ModelDetail {
    pub kind: String,
    pub description: String,
    pub artifacts: Vec<String>,
    /// `movement` for a model whose results follow the movement output contract, else `null`.
    pub output: Option<String>,
    /// The job input as a JSON Schema object: per field its `type`, `description`, `default`
    /// (the model's documented default), `minimum`, `maximum` and `x-unit`, and `x-order` (the
    /// field order a form shows); posture publishes the `Assessment` schema; `null` for a model
    /// that publishes none.
    #[schema(value_type = Option<Object>)]
    pub input_schema: serde_json::Value,
    /// Keys, labels, units and sign conventions of the result's quantities in display order
    /// (model-specific; `null` when the model publishes none): the one source the browser
    /// takes its table labels from.
    #[schema(value_type = Option<Object>)]
    pub names: serde_json::Value,
}

/// One model the server runs: its input schema with defaults, units and ranges (from which the
/// browser builds its form) and the names of its result's quantities.
#[utoipa::path(get, path = "/api/v1/models/{kind}", tag = "meta", security(("bearer" = [])),
    params(("kind" = String, Path, description = "Model kind, e.g. posture")),
    responses((status = 200, body = ModelDetail), (status = 401, body = ErrorBody), (status = 404, body = ErrorBody)))]
pub async fn get_model(
    State(ctx): State<ApiContext>,
    _who: Principal,
    axum::extract::Path(kind): axum::extract::Path<String>,
) -> Result<Json<ModelDetail>> {
    let m = ctx
        .hub
        .registry()
        .get(&kind)
        .ok_or(super::error::Error::NotFound("model"))?;
    Ok(Json(ModelDetail {
        kind: m.kind().into(),
        description: m.description().into(),
        artifacts: m.artifacts().iter().map(|a| a.name.to_string()).collect(),
        output: m.output().map(str::to_string),
        input_schema: m.input_schema(),
        names: m.names(),
    }))
}

/// The models this server runs (the job `kind`s).
#[utoipa::path(get, path = "/api/v1/models", tag = "meta", security(("bearer" = [])),
    responses((status = 200, body = Vec<ModelInfo>), (status = 401, body = ErrorBody)))]
pub async fn list_models(State(ctx): State<ApiContext>, _who: Principal) -> Json<Vec<ModelInfo>> {
    Json(
        ctx.hub
            .registry()
            .models()
            .map(|m| ModelInfo {
                kind: m.kind().into(),
                description: m.description().into(),
                artifacts: m.artifacts().iter().map(|a| a.name.to_string()).collect(),
                output: m.output().map(str::to_string),
            })
            .collect(),
    )
}

/// Who the bearer token is.
#[derive(Serialize, ToSchema)]
#[schema(example = json!({"token_id": 2, "organization_id": 1, "organization": "default", "role": "clinician"}))]
pub struct Session {
    pub token_id: i64,
    pub organization_id: i64,
    pub organization: String,
    pub role: Role,
}

/// Describe the caller's token (use it to check a token at sign-in).
#[utoipa::path(get, path = "/api/v1/session", tag = "meta", security(("bearer" = [])),
    responses((status = 200, body = Session), (status = 401, body = ErrorBody)))]
pub async fn session(State(ctx): State<ApiContext>, who: Principal) -> Result<Json<Session>> {
    let organization = ctx.db.org_name(who.org_id).await?;
    Ok(Json(Session {
        token_id: who.token_id,
        organization_id: who.org_id,
        organization,
        role: who.role,
    }))
}

/// Query of `GET /api/v1/audit`.
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct AuditQuery {
    /// Only entries of this patient.
    patient_id: Option<i64>,
    /// Page size, 1 to 100 (default 50).
    limit: Option<i64>,
    /// Entries to skip (default 0).
    offset: Option<i64>,
}

/// The audit log of the organization, newest first (admin only): which token read or changed
/// which patient record, and when.
#[utoipa::path(get, path = "/api/v1/audit", tag = "meta", params(AuditQuery), security(("bearer" = [])),
    responses((status = 200, body = Vec<AuditEntry>), (status = 401, body = ErrorBody),
        (status = 403, body = ErrorBody), (status = 422, body = ErrorBody)))]
pub async fn list_audit(
    State(ctx): State<ApiContext>,
    who: Principal,
    q: Params,
) -> Result<Json<Vec<AuditEntry>>> {
    require_admin(&who)?;
    q.only(&["patient_id", "limit", "offset"])?;
    let (limit, offset) = q.page()?;
    let patient_id = q.int("patient_id", 1, i64::MAX)?;
    Ok(Json(
        ctx.db
            .list_audit(who.org_id, patient_id, limit, offset)
            .await?,
    ))
}
