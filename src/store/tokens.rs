//! Organizations and bearer tokens.
//!
//! Tokens are 32 random bytes from the OS (256 bits of entropy), so they cannot be guessed or
//! brute-forced from their hash: a slow password hash (argon2) would add nothing but per-request
//! latency. We store only SHA-256(token) and look tokens up by that hash.

use sha2::{Digest, Sha256};

use super::{Db, Result};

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
        sqlx::query("INSERT INTO organizations (name) VALUES (?) ON CONFLICT (name) DO NOTHING")
            .bind(name)
            .execute(&self.pool)
            .await?;
        Ok(
            sqlx::query_scalar("SELECT id FROM organizations WHERE name = ?")
                .bind(name)
                .fetch_one(&self.pool)
                .await?,
        )
    }

    /// Creates a token for organization `org` (created if needed) and returns it in clear text:
    /// this is the only time it exists outside the caller's hands.
    pub async fn create_token(&self, org: &str, role: Role, label: Option<&str>) -> Result<String> {
        let org_id = self.ensure_org(org).await?;
        let token = new_token();
        sqlx::query(
            "INSERT INTO tokens (org_id, role, hash, prefix, label) VALUES (?, ?, ?, ?, ?)",
        )
        .bind(org_id)
        .bind(role.as_str())
        .bind(hash_token(&token))
        .bind(&token[..TOKEN_PREFIX.len() + 6])
        .bind(label)
        .execute(&self.pool)
        .await?;
        Ok(token)
    }

    /// Resolves a bearer token to its principal, or `None` if unknown or revoked.
    pub async fn authenticate(&self, token: &str) -> Result<Option<Principal>> {
        let row: Option<(i64, i64, String)> = sqlx::query_as(
            "SELECT id, org_id, role FROM tokens WHERE hash = ? AND revoked_at IS NULL",
        )
        .bind(hash_token(token))
        .fetch_optional(&self.pool)
        .await?;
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
