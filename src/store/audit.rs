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
#[schema(example = json!({"id": 17, "at": "2026-01-05T10:02:00.000Z", "token_id": 2, "patient_id": 1,
    "action": "read", "resource": "assessment", "resource_id": 3}))]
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

/// Audit entries of one request, waiting to be committed.
pub struct Pending {
    org_id: i64,
    token_id: i64,
    action: Action,
    touches: Vec<Touch>,
    done: tokio::sync::oneshot::Sender<Result<(), String>>,
}

/// Starts the audit writer: one task that commits the entries of all requests waiting at that
/// moment in a single transaction (group commit). A request is answered only after its entries
/// are committed (durable, `synchronous=FULL`), yet under load one fsync serves many requests
/// instead of one each, which is what limits the throughput of reads that must be audited.
pub(crate) fn start_writer(pool: sqlx::SqlitePool) -> tokio::sync::mpsc::Sender<Pending> {
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Pending>(4096);
    tokio::spawn(async move {
        while let Some(first) = rx.recv().await {
            let mut batch = vec![first];
            while batch.len() < 512 {
                match rx.try_recv() {
                    Ok(p) => batch.push(p),
                    Err(_) => break,
                }
            }
            let res = write_batch(&pool, &batch).await.map_err(|e| e.to_string());
            for p in batch {
                let _ = p.done.send(res.clone());
            }
        }
    });
    tx
}

async fn write_batch(pool: &sqlx::SqlitePool, batch: &[Pending]) -> Result<(), sqlx::Error> {
    let mut tx = pool.begin().await?;
    for p in batch {
        // At most 100 touches a request (page size): 600 bind parameters, well under SQLite's limit.
        for chunk in p.touches.chunks(100) {
            let mut qb = sqlx::QueryBuilder::new(
                "INSERT INTO audit_log (org_id, token_id, patient_id, action, resource, resource_id) ",
            );
            qb.push_values(chunk, |mut b, t| {
                b.push_bind(p.org_id)
                    .push_bind(p.token_id)
                    .push_bind(t.patient_id)
                    .push_bind(p.action.as_str())
                    .push_bind(t.resource)
                    .push_bind(t.resource_id);
            });
            qb.build().execute(&mut *tx).await?;
        }
    }
    tx.commit().await
}

impl Db {
    /// Records that `token_id` performed `action` on each of `touches`; returns once committed.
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
        let (done, wait) = tokio::sync::oneshot::channel();
        let pending = Pending {
            org_id,
            token_id,
            action,
            touches: touches.to_vec(),
            done,
        };
        let closed = || sqlx::Error::PoolClosed;
        self.audit_tx.send(pending).await.map_err(|_| closed())?;
        match wait.await {
            Ok(Ok(())) => Ok(()),
            Ok(Err(msg)) => Err(sqlx::Error::Protocol(msg).into()),
            Err(_) => Err(closed().into()),
        }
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
