//! What the JSON parser's errors say, in the configuration's terms.

/// serde_json's message. A data error loses its " at line L column C"
/// (the path says where); malformed JSON keeps it (the path cannot).
pub(super) fn json_rule(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    if e.is_data() {
        if let Some(i) = msg.rfind(" at line ") {
            return msg[..i].to_string();
        }
    }
    msg
}

/// Where an array stands for one of the configuration's objects (serde
/// would read it positionally); `None` for malformed JSON, which the
/// deserializer reports itself.
pub(super) fn array_for_object(text: &str) -> Option<String> {
    let doc: serde_json::Value = serde_json::from_str(text).ok()?;
    if doc.is_array() {
        return Some("(document)".into());
    }
    let found = [
        "landing_beam",
        "floating_beam",
        "touchdown",
        "start",
        "rotation",
        "waves",
        "water",
        "time",
        "output",
    ]
    .into_iter()
    .find(|k| doc.get(k).is_some_and(serde_json::Value::is_array))
    .map(str::to_string);
    // The motion is an array of phase objects, each read by name too.
    found.or_else(|| {
        let phases = doc.get("motion")?.as_array()?;
        let i = phases.iter().position(|p| {
            p.is_array() || p.get("until").is_some_and(serde_json::Value::is_array)
        })?;
        Some(if phases[i].is_array() {
            format!("motion[{i}]")
        } else {
            format!("motion[{i}].until")
        })
    })
}

/// The number serde_json could not hold (e.g. `1e999`), as written; empty
/// for every other error.
pub(super) fn number_token(text: &str, e: &serde_json::Error) -> String {
    if !e.to_string().starts_with("number out of range") {
        return String::new();
    }
    let Some(line) = text.lines().nth(e.line().saturating_sub(1)) else {
        return String::new();
    };
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-');
    let bytes = line.as_bytes();
    let mut end = e.column().min(bytes.len());
    while end < bytes.len() && is_num(bytes[end]) {
        end += 1;
    }
    let mut start = end;
    while start > 0 && is_num(bytes[start - 1]) {
        start -= 1;
    }
    line[start..end].to_string()
}
