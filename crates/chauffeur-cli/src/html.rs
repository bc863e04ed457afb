//! Writing HTML safely: every page is rendered with HTML autoescaping on, data for a page's
//! script is serialised so that it cannot end the element that holds it, and a page's
//! Content-Security-Policy allows its own script and styles only, by their SHA-256 hashes (no
//! `'unsafe-inline'`, so an injected `<script>` or `onerror=` handler would not run even if
//! some string escaped its escaping).

use base64::Engine;
use sha2::{Digest, Sha256};

/// A template environment that escapes every value for HTML, whatever the template's name
/// (minijinja's default decides by the name's suffix; a page's safety must not hang on it).
/// Only values made with [`minijinja::Value::from_safe_string`] are inserted as they are: the
/// page's own script, styles, data blocks and tables this program built with [`escape`].
pub fn environment() -> minijinja::Environment<'static> {
    let mut env = minijinja::Environment::new();
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::Html);
    env
}

/// Text as HTML text or an attribute value: `&`, `<`, `>`, `"` and `'` as entities.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#x27;"),
            c => out.push(c),
        }
    }
    out
}

/// JSON for a `<script type="application/json">` block: `<`, `>` and `&` as `\u003c`,
/// `\u003e`, `\u0026`, so that no string in it can close the block (`</script>`) or open a
/// comment (`<!--`), and U+2028/U+2029 as escapes (line terminators to older JavaScript). Each
/// of these can only occur inside a JSON string, where the escape means the same character.
pub fn script_json(value: &serde_json::Value) -> Result<String, serde_json::Error> {
    let text = serde_json::to_string(value)?;
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    Ok(out)
}

/// A Content-Security-Policy source for an inline element's exact text: `'sha256-…'`.
pub fn csp_hash(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    format!("'sha256-{}'", base64::engine::general_purpose::STANDARD.encode(digest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_cannot_close_their_data_block_or_become_markup() {
        let hostile = "</script><script>alert(1)</script><!--\u{2028}&";
        let json = script_json(&serde_json::json!({ "name": hostile })).unwrap();
        for bad in ['<', '>', '&', '\u{2028}'] {
            assert!(!json.contains(bad), "{json}");
        }
        // It is still the same JSON.
        let back: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(back["name"], hostile);
        assert_eq!(
            escape("<img src=x onerror=\"a('b')\">&"),
            "&lt;img src=x onerror=&quot;a(&#x27;b&#x27;)&quot;&gt;&amp;"
        );
        // Every template escapes, whatever its name.
        let mut env = environment();
        env.add_template("plain", "{{ s }}").unwrap();
        let out = env.get_template("plain").unwrap().render(minijinja::context! { s => hostile }).unwrap();
        assert!(!out.contains('<'), "{out}");
    }

    #[test]
    fn the_hash_is_the_policy_spelling_of_sha256() {
        // The CSP level 2 specification's example: `alert('Hello, world.');`.
        assert_eq!(csp_hash("alert('Hello, world.');"), "'sha256-qznLcsROx4GACP2dm0UCKCzCG+HiZ1guq6ZZDob/Tng='");
    }
}
