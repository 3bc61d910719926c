//! Request extractors that turn every rejection into our JSON [`Error`]: bodies (size limit,
//! content type, syntax, unknown fields, types), path ids, query parameters and the bearer token.

use std::collections::HashMap;

use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{StatusCode, header, request::Parts};
use serde::de::DeserializeOwned;

use super::ApiContext;
use super::error::Error;
use crate::models::serde_field_path;
use crate::store::tokens::{Principal, Role};

/// A JSON body deserialized with field-path errors.
pub struct ApiJson<T>(pub T);

impl<T: DeserializeOwned> FromRequest<ApiContext> for ApiJson<T> {
    type Rejection = Error;

    async fn from_request(req: Request, state: &ApiContext) -> Result<Self, Error> {
        if let Some(ct) = req.headers().get(header::CONTENT_TYPE) {
            let ct = ct.to_str().unwrap_or("");
            let mime = ct
                .split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase();
            if mime != "application/json" && !mime.ends_with("+json") {
                return Err(Error::UnsupportedMediaType);
            }
        }
        let bytes = Bytes::from_request(req, state).await.map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                Error::PayloadTooLarge(state.config.max_body_bytes)
            } else {
                Error::BadRequest {
                    code: "bad_body",
                    message: e.body_text(),
                }
            }
        })?;
        parse_json(&bytes).map(ApiJson)
    }
}

/// Parses a JSON document into `T`, mapping syntax errors to 400 and data errors (unknown field,
/// wrong type, out of range) to 422 with the field's path.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, Error> {
    let syntax = |msg: String| Error::BadRequest {
        code: "malformed_json",
        message: format!("request body is not valid JSON: {msg}"),
    };
    // Every request body of this API is an object; say so rather than report `[0]`.
    if bytes.iter().find(|b| !b.is_ascii_whitespace()) != Some(&b'{') {
        return Err(Error::Invalid {
            field: None,
            message: "request body must be a JSON object".into(),
        });
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.to_string();
        if inner.classify() != serde_json::error::Category::Data {
            return syntax(msg);
        }
        let field = serde_field_path(&path, &msg);
        Error::Invalid {
            field: (!field.is_empty()).then_some(field),
            message: msg,
        }
    })?;
    de.end().map_err(|e| syntax(e.to_string()))?;
    Ok(value)
}

/// A positive integer id from the path.
pub struct PathId(pub i64);

fn parse_id(name: &str, s: &str) -> Result<i64, Error> {
    s.parse::<i64>()
        .ok()
        .filter(|v| *v > 0)
        .ok_or_else(|| Error::invalid(name, format!("must be a positive integer id, got '{s}'")))
}

async fn raw_params<S: Send + Sync>(
    parts: &mut Parts,
    state: &S,
) -> Result<Vec<(String, String)>, Error> {
    let raw = axum::extract::RawPathParams::from_request_parts(parts, state)
        .await
        .map_err(|_| Error::NotFound("route"))?;
    Ok(raw
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect())
}

impl<S: Send + Sync> FromRequestParts<S> for PathId {
    type Rejection = Error;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Error> {
        match raw_params(parts, state).await?.as_slice() {
            [(name, value), ..] => Ok(PathId(parse_id(name, value)?)),
            _ => Err(Error::NotFound("route")),
        }
    }
}

/// An id and a string from the path (e.g. `/jobs/{id}/{artifact}`).
pub struct PathIdAnd(pub i64, pub String);

impl<S: Send + Sync> FromRequestParts<S> for PathIdAnd {
    type Rejection = Error;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Error> {
        match raw_params(parts, state).await?.as_slice() {
            [(n1, v1), (_, v2)] => Ok(PathIdAnd(parse_id(n1, v1)?, v2.clone())),
            _ => Err(Error::NotFound("route")),
        }
    }
}

/// Two ids from the path (e.g. `/patients/{id}/assessments/{version}`).
pub struct PathIds(pub i64, pub i64);

impl<S: Send + Sync> FromRequestParts<S> for PathIds {
    type Rejection = Error;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Error> {
        match raw_params(parts, state).await?.as_slice() {
            [(n1, v1), (n2, v2)] => Ok(PathIds(parse_id(n1, v1)?, parse_id(n2, v2)?)),
            _ => Err(Error::NotFound("route")),
        }
    }
}

/// Query parameters, checked one by one so that each error names its parameter; unknown
/// parameters are rejected.
pub struct Params {
    map: HashMap<String, String>,
}

impl<S: Send + Sync> FromRequestParts<S> for Params {
    type Rejection = Error;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Error> {
        let q = parts.uri.query().unwrap_or("");
        let pairs: Vec<(String, String)> =
            serde_urlencoded::from_str(q).map_err(|e| Error::BadRequest {
                code: "bad_query",
                message: format!("query string cannot be parsed: {e}"),
            })?;
        let mut map = HashMap::new();
        for (k, v) in pairs {
            if map.insert(k.clone(), v).is_some() {
                return Err(Error::invalid(k, "given more than once"));
            }
        }
        Ok(Params { map })
    }
}

impl Params {
    /// Rejects any parameter not in `allowed`.
    pub fn only(&self, allowed: &[&str]) -> Result<(), Error> {
        let mut unknown: Vec<&String> = self
            .map
            .keys()
            .filter(|k| !allowed.contains(&k.as_str()))
            .collect();
        unknown.sort();
        match unknown.first() {
            Some(k) => Err(Error::invalid(
                k.as_str(),
                format!("unknown query parameter; allowed: {}", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }

    /// An integer parameter in `min..=max`.
    pub fn int(&self, name: &str, min: i64, max: i64) -> Result<Option<i64>, Error> {
        let Some(s) = self.map.get(name) else {
            return Ok(None);
        };
        match s.parse::<i64>() {
            Ok(v) if (min..=max).contains(&v) => Ok(Some(v)),
            _ => Err(Error::invalid(
                name,
                format!("must be an integer between {min} and {max}"),
            )),
        }
    }

    /// A string parameter of 1..=`max_len` characters.
    pub fn string(&self, name: &str, max_len: usize) -> Result<Option<&str>, Error> {
        let Some(s) = self.map.get(name) else {
            return Ok(None);
        };
        let n = s.chars().count();
        if n == 0 || n > max_len {
            return Err(Error::invalid(
                name,
                format!("must be 1 to {max_len} characters"),
            ));
        }
        Ok(Some(s.as_str()))
    }

    /// `limit` (1..=100, default 50) and `offset` (0..=10^9, default 0).
    pub fn page(&self) -> Result<(i64, i64), Error> {
        Ok((
            self.int("limit", 1, 100)?.unwrap_or(50),
            self.int("offset", 0, 1_000_000_000)?.unwrap_or(0),
        ))
    }
}

/// The caller, from `Authorization: Bearer <token>`.
impl FromRequestParts<ApiContext> for Principal {
    type Rejection = Error;

    async fn from_request_parts(parts: &mut Parts, state: &ApiContext) -> Result<Self, Error> {
        let token = parts
            .headers
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| {
                let (scheme, rest) = v.split_once(' ')?;
                scheme.eq_ignore_ascii_case("bearer").then(|| rest.trim())
            })
            .filter(|t| !t.is_empty() && t.len() <= 256)
            .ok_or(Error::Unauthorized)?;
        state
            .db
            .authenticate(token)
            .await?
            .ok_or(Error::Unauthorized)
    }
}

/// Fails with 403 unless the caller is an admin.
pub fn require_admin(p: &Principal) -> Result<(), Error> {
    if p.role == Role::Admin {
        Ok(())
    } else {
        Err(Error::Forbidden("this action needs an admin token"))
    }
}
