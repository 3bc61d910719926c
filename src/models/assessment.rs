//! Validation of stored assessment bodies, by the posture model's own schema
//! (`motus_posture::Assessment`: unknown fields rejected, every number range-checked).

use serde_json::Value;

use super::{FieldError, parse_field};

/// Checks an assessment body; the error's field is a JSON path inside the body.
pub fn validate_assessment(data: &Value) -> Result<(), FieldError> {
    if !data.is_object() {
        return Err(FieldError::new("", "an assessment must be a JSON object"));
    }
    let a: motus_posture::Assessment = parse_field(data)?;
    a.validate()
        .map_err(|e| FieldError::new(e.field, e.message))
}
