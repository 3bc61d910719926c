//! Organizations and bearer tokens.
//!
//! Tokens are 32 random bytes from the OS (256 bits of entropy), so they cannot be guessed or
//! brute-forced from their hash: a slow password hash (argon2) would add nothing but per-request
//! latency. We store only SHA-256(token) and look tokens up by that hash.

use std::collections::HashMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde::Serialize;
use sha2::{Digest, Sha256};
use utoipa::ToSchema;

use super::{Db, Result};

/// A token as listed: never its secret, which is shown once at creation only.
#[derive(Debug, Clone, Serialize, sqlx::FromRow, ToSchema)]
#[schema(example = json!({"id": 2, "organization": "default", "role": "clinician",
    "prefix": "motus_3fa81c", "label": "gait lab PC", "created_at": "2026-01-05T10:00:00.000Z",
    "expires_at": "2026-04-05T10:00:00.000Z", "last_used_at": "2026-01-06T08:12:00.000Z",
    "revoked_at": null}))]
pub struct TokenInfo {
    #[schema(minimum = 1)]
    pub id: i64,
    pub organization: String,
    /// `admin` or `clinician`.
    pub role: String,
    /// The first characters of the token, to recognise it.
    pub prefix: String,
    pub label: Option<String>,
    pub created_at: String,
    /// After it the token is refused (401); none: it does not expire.
    pub expires_at: Option<String>,
    /// When the token was last accepted (updated at most once a minute).
    pub last_used_at: Option<String>,
    /// When it was revoked (then refused, 401).
    pub revoked_at: Option<String>,
}

const TOKEN_INFO_COLS: &str = "t.id, o.name AS organization, t.role, t.prefix, t.label, \
    t.created_at, t.expires_at, t.last_used_at, t.revoked_at";

/// How often `last_used_at` is written for one token: a write on every request would serialize
/// all reads on SQLite's single writer.
const LAST_USED_EVERY: Duration = Duration::from_secs(60);

/// When each token's `last_used_at` was last written by this process.
#[derive(Default)]
pub(crate) struct LastUsed(Mutex<HashMap<i64, Instant>>);

impl LastUsed {
    /// True if `token_id`'s `last_used_at` is due for a write (and notes that it is written).
    fn due(&self, token_id: i64) -> bool {
        let mut m = self.0.lock().expect("last-used map");
        let now = Instant::now();
        match m.get(&token_id) {
            Some(t) if now.duration_since(*t) < LAST_USED_EVERY => false,
            _ => {
                m.insert(token_id, now);
                true
            }
        }
    }
}

/// Role of a token. Admins can also delete patients and read the audit log.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Admin,
    Clinician,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Admin => "admin",
            Role::Clinician => "clinician",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "admin" => Some(Role::Admin),
            "clinician" => Some(Role::Clinician),
            _ => None,
        }
    }
}

/// Who is calling: resolved from a valid bearer token.
#[derive(Debug, Clone, Copy)]
pub struct Principal {
    pub token_id: i64,
    pub org_id: i64,
    pub role: Role,
}

/// Token string prefix, so that a leaked token is recognisable (e.g. by secret scanners).
const TOKEN_PREFIX: &str = "motus_";

pub fn hash_token(token: &str) -> Vec<u8> {
    Sha256::digest(token.as_bytes()).to_vec()
}

fn new_token() -> String {
    let mut bytes = [0u8; 32];
    getrandom::fill(&mut bytes).expect("the operating system's random source failed");
    format!("{TOKEN_PREFIX}{}", hex::encode(bytes))
}

impl Db {
    pub async fn token_count(&self) -> Result<i64> {
        Ok(
            sqlx::query_scalar("SELECT COUNT(*) FROM tokens WHERE revoked_at IS NULL")
                .fetch_one(&self.pool)
                .await?,
        )
    }

    /// Returns the id of organization `name`, creating it if needed.
    pub async fn ensure_org(&self, name: &str) -> Result<i64> {
        sqlx::query("INSERT INTO organizations (name) VALUES ($1) ON CONFLICT (name) DO NOTHING")
            .bind(name)
            .execute(&self.pool)
            .await?;
        Ok(
            sqlx::query_scalar("SELECT id FROM organizations WHERE name = $1")
                .bind(name)
                .fetch_one(&self.pool)
                .await?,
        )
    }

    /// The name of organization `id`.
    pub async fn org_name(&self, id: i64) -> Result<String> {
        Ok(
            sqlx::query_scalar("SELECT name FROM organizations WHERE id = $1")
                .bind(id)
                .fetch_one(&self.pool)
                .await?,
        )
    }

    /// Creates a token for organization `org` (created if needed), valid for `expires_in_days`
    /// days if given, and returns its id and the token in clear text: this is the only time it
    /// exists outside the caller's hands.
    pub async fn create_token(
        &self,
        org: &str,
        role: Role,
        label: Option<&str>,
        expires_in_days: Option<u32>,
    ) -> Result<(i64, String)> {
        let org_id = self.ensure_org(org).await?;
        self.create_token_in(org_id, role, label, expires_in_days)
            .await
    }

    /// Like [`Db::create_token`], for an existing organization by id.
    pub async fn create_token_in(
        &self,
        org_id: i64,
        role: Role,
        label: Option<&str>,
        expires_in_days: Option<u32>,
    ) -> Result<(i64, String)> {
        let token = new_token();
        let id = sqlx::query_scalar(sqlx::AssertSqlSafe(format!(
            "INSERT INTO tokens (org_id, role, hash, prefix, label, expires_at)
             VALUES ($1, $2, $3, $4, $5, CASE WHEN $6 IS NULL THEN NULL ELSE {} END)
             RETURNING id",
            self.backend.days_from_now("$6")
        )))
        .bind(org_id)
        .bind(role.as_str())
        .bind(hash_token(&token))
        .bind(&token[..TOKEN_PREFIX.len() + 6])
        .bind(label)
        .bind(expires_in_days.map(i64::from))
        .fetch_one(&self.pool)
        .await?;
        Ok((id, token))
    }

    /// The tokens of organization `org_id` (all organizations' with `None`), oldest first.
    pub async fn list_tokens(&self, org_id: Option<i64>) -> Result<Vec<TokenInfo>> {
        Ok(sqlx::query_as(sqlx::AssertSqlSafe(format!(
            "SELECT {TOKEN_INFO_COLS} FROM tokens t JOIN organizations o ON o.id = t.org_id
             WHERE $1 IS NULL OR t.org_id = $1 ORDER BY t.id"
        )))
        .bind(org_id)
        .fetch_all(&self.pool)
        .await?)
    }

    /// One token of organization `org_id` (any organization's with `None`).
    pub async fn get_token(&self, org_id: Option<i64>, id: i64) -> Result<Option<TokenInfo>> {
        Ok(sqlx::query_as(sqlx::AssertSqlSafe(format!(
            "SELECT {TOKEN_INFO_COLS} FROM tokens t JOIN organizations o ON o.id = t.org_id
             WHERE ($1 IS NULL OR t.org_id = $1) AND t.id = $2"
        )))
        .bind(org_id)
        .bind(id)
        .fetch_optional(&self.pool)
        .await?)
    }

    /// Revokes a token of organization `org_id` (any organization's with `None`); from then on
    /// it is refused. Returns false if there is no such token; revoking twice keeps the first
    /// time.
    pub async fn revoke_token(&self, org_id: Option<i64>, id: i64) -> Result<bool> {
        let r = sqlx::query(sqlx::AssertSqlSafe(format!(
            "UPDATE tokens SET revoked_at = COALESCE(revoked_at, {})
             WHERE ($1 IS NULL OR org_id = $1) AND id = $2",
            self.backend.now()
        )))
        .bind(org_id)
        .bind(id)
        .execute(&self.pool)
        .await?;
        Ok(r.rows_affected() > 0)
    }

    /// Resolves a bearer token to its principal, or `None` if unknown, revoked or expired.
    /// Notes the use in `last_used_at` (at most once a minute per token).
    pub async fn authenticate(&self, token: &str) -> Result<Option<Principal>> {
        let now = self.backend.now();
        let row: Option<(i64, i64, String)> = sqlx::query_as(sqlx::AssertSqlSafe(format!(
            "SELECT id, org_id, role FROM tokens WHERE hash = $1 AND revoked_at IS NULL
             AND (expires_at IS NULL OR expires_at > {now})"
        )))
        .bind(hash_token(token))
        .fetch_optional(&self.pool)
        .await?;
        if let Some((id, ..)) = &row
            && self.last_used.due(*id)
        {
            sqlx::query(sqlx::AssertSqlSafe(format!(
                "UPDATE tokens SET last_used_at = {now} WHERE id = $1"
            )))
            .bind(id)
            .execute(&self.pool)
            .await?;
        }
        Ok(row.and_then(|(token_id, org_id, role)| {
            Role::parse(&role).map(|role| Principal {
                token_id,
                org_id,
                role,
            })
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_random_and_hash_is_sha256() {
        let a = new_token();
        let b = new_token();
        assert_ne!(a, b);
        assert_eq!(a.len(), TOKEN_PREFIX.len() + 64);
        // SHA-256("abc") from FIPS 180-2, appendix B.1.
        assert_eq!(
            hex::encode(hash_token("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
