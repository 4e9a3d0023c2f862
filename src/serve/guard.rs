//! What `heft serve` refuses before a request reaches its route: another
//! site's page and a DNS-rebinding page (by the `Origin` and `Host`
//! headers), and bodies without the type their route reads (a body a form
//! or `text/plain` could send, which a browser posts cross-site without
//! asking the server first).
//!
//! DNS rebinding points an attacker's name at the server's address, so the
//! page's requests carry that name as their `Host`: a `Host` is answered
//! only when it is an IP address (a page at an address is of that address,
//! no rebinding), `localhost`, or a name the server was started to allow.

/// Why a request's `Host` is refused, if it is.
///
/// `host` is the header's value (`name[:port]`, `[v6]:port`); none (an
/// HTTP/1.0 client that sends none) is answered.
pub fn host_refusal(host: Option<&str>, allowed: &[String]) -> Option<String> {
    let host = host?.trim();
    let name = host_name(host);
    let ok = name.parse::<std::net::IpAddr>().is_ok()
        || name.eq_ignore_ascii_case("localhost")
        || allowed.iter().any(|a| a.eq_ignore_ascii_case(name));
    (!ok).then(|| {
        format!(
            "requests for host '{name}' are refused: heft serve answers its IP address, \
             localhost, or a name it was started to allow (a page under another name may be \
             a DNS-rebinding attack)"
        )
    })
}

/// The name of a `Host` value: without its port and an IPv6 address's
/// brackets.
fn host_name(host: &str) -> &str {
    if let Some(rest) = host.strip_prefix('[') {
        return rest.split(']').next().unwrap_or(rest);
    }
    match host.rsplit_once(':') {
        Some((name, port)) if port.chars().all(|c| c.is_ascii_digit()) => name,
        _ => host,
    }
}

/// Why a request from the page at `origin` is refused, if it is: an
/// `Origin` that is not the server's own (`http://` or, behind a TLS proxy,
/// `https://` and the `Host`).
pub fn origin_refusal(origin: Option<&str>, host: Option<&str>) -> Option<String> {
    let (origin, host) = (origin?, host?);
    let own = origin == format!("http://{host}") || origin == format!("https://{host}");
    (!own).then(|| format!("requests from the page of {origin} are refused"))
}

/// What a route's body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// JSON (`application/json`).
    Json,
    /// A file's bytes: any type but the ones a form or a plain-text post
    /// sends.
    File,
}

/// Types a page of another site may post without the server's consent
/// (the CORS "simple" request types).
const FORM_TYPES: [&str; 3] = [
    "application/x-www-form-urlencoded",
    "multipart/form-data",
    "text/plain",
];

/// Why a body of `content_type` is refused by a route that reads `kind`,
/// if it is. An empty body needs no type.
pub fn body_refusal(kind: BodyKind, content_type: Option<&str>, empty: bool) -> Option<String> {
    if empty {
        return None;
    }
    let media = content_type
        .map(|t| t.split(';').next().unwrap_or(t).trim().to_ascii_lowercase())
        .unwrap_or_default();
    match kind {
        BodyKind::Json if media == "application/json" => None,
        BodyKind::Json => Some(format!(
            "the body is JSON and must say so (Content-Type: application/json), not {}",
            if media.is_empty() { "none" } else { &media }
        )),
        BodyKind::File if !media.is_empty() && !FORM_TYPES.contains(&media.as_str()) => None,
        BodyKind::File => Some(format!(
            "a file's bytes must come as application/octet-stream (or the file's own type), not {}",
            if media.is_empty() { "none" } else { &media }
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rebinding_name_is_refused_and_addresses_are_answered() {
        let allowed = vec!["heft.lan".to_string()];
        for ok in [
            "127.0.0.1:8717",
            "192.168.1.20:8717",
            "[::1]:8717",
            "localhost:8717",
            "LOCALHOST",
            "heft.lan:8717",
        ] {
            assert_eq!(host_refusal(Some(ok), &allowed), None, "{ok}");
        }
        assert_eq!(host_refusal(None, &allowed), None);
        let e = host_refusal(Some("evil.example:8717"), &allowed).unwrap();
        assert!(e.contains("'evil.example'"), "{e}");
        assert!(host_refusal(Some("127.0.0.1.evil.example"), &[]).is_some());
    }

    #[test]
    fn only_the_servers_own_page_may_call_it() {
        let host = Some("127.0.0.1:8717");
        assert_eq!(origin_refusal(Some("http://127.0.0.1:8717"), host), None);
        assert_eq!(origin_refusal(Some("https://127.0.0.1:8717"), host), None);
        assert_eq!(origin_refusal(None, host), None);
        assert!(origin_refusal(Some("http://evil.example"), host).is_some());
    }

    #[test]
    fn bodies_must_carry_a_type_no_form_can_send() {
        use BodyKind::*;
        assert_eq!(
            body_refusal(Json, Some("application/json; charset=utf-8"), false),
            None
        );
        assert!(body_refusal(Json, Some("text/plain"), false).is_some());
        assert!(body_refusal(Json, None, false).unwrap().contains("none"));
        assert_eq!(body_refusal(Json, None, true), None);
        assert_eq!(
            body_refusal(File, Some("application/octet-stream"), false),
            None
        );
        assert_eq!(body_refusal(File, Some("model/gltf-binary"), false), None);
        assert!(body_refusal(File, Some("multipart/form-data; boundary=x"), false).is_some());
        assert!(body_refusal(File, None, false).is_some());
    }
}
