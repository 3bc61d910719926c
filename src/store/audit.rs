//! The audit log: which token read or changed which patient record, and when.

use serde::Serialize;
use utoipa::ToSchema;

use super::{Db, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    Read,
    Create,
    Update,
    Delete,
}

impl Action {
    fn as_str(self) -> &'static str {
        match self {
            Action::Read => "read",
            Action::Create => "create",
            Action::Update => "update",
            Action::Delete => "delete",
        }
    }
}

/// One audit entry.
#[derive(Debug, Clone, Serialize, sqlx::FromRow, ToSchema)]
pub struct AuditEntry {
    pub id: i64,
    pub at: String,
    pub token_id: i64,
    pub patient_id: i64,
    /// `read`, `create`, `update` or `delete`.
    pub action: String,
    /// `patient`, `assessment` or `job`.
    pub resource: String,
    pub resource_id: i64,
}

/// One record touched by a request.
#[derive(Debug, Clone, Copy)]
pub struct Touch {
    pub patient_id: i64,
    pub resource: &'static str,
    pub resource_id: i64,
}

impl Db {
    /// Records that `token_id` performed `action` on each of `touches`, in one statement.
    pub async fn audit(
        &self,
        org_id: i64,
        token_id: i64,
        action: Action,
        touches: &[Touch],
    ) -> Result<()> {
        if touches.is_empty() {
            return Ok(());
        }
        let mut qb = sqlx::QueryBuilder::new(
            "INSERT INTO audit_log (org_id, token_id, patient_id, action, resource, resource_id) ",
        );
        qb.push_values(touches, |mut b, t| {
            b.push_bind(org_id)
                .push_bind(token_id)
                .push_bind(t.patient_id)
                .push_bind(action.as_str())
                .push_bind(t.resource)
                .push_bind(t.resource_id);
        });
        qb.build().execute(&self.pool).await?;
        Ok(())
    }

    pub async fn list_audit(
        &self,
        org_id: i64,
        patient_id: Option<i64>,
        limit: i64,
        offset: i64,
    ) -> Result<Vec<AuditEntry>> {
        Ok(sqlx::query_as(
            "SELECT id, at, token_id, patient_id, action, resource, resource_id FROM audit_log
             WHERE org_id = ?1 AND (?2 IS NULL OR patient_id = ?2)
             ORDER BY id DESC LIMIT ?3 OFFSET ?4",
        )
        .bind(org_id)
        .bind(patient_id)
        .bind(limit)
        .bind(offset)
        .fetch_all(&self.pool)
        .await?)
    }
}
