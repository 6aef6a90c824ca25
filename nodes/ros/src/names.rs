//! Name resolution and remapping, as rcl does it: relative names live in the node's
//! namespace, `~` is the node's private namespace, and `-r from:=to` rules (matched on the
//! resolved name, first match wins) replace whole names.

use crate::args::Remap;
use crate::error::GlueError;

fn check(name: &str) -> Result<(), GlueError> {
    let bad = |reason: &str| {
        Err(GlueError::Name {
            name: name.to_string(),
            reason: reason.to_string(),
        })
    };
    if name.is_empty() {
        return bad("empty");
    }
    if name.contains("//") {
        return bad("repeated '/'");
    }
    if name.len() > 1 && name.ends_with('/') {
        return bad("ends with '/'");
    }
    for token in name.split('/').filter(|t| !t.is_empty()) {
        if token.chars().next().is_some_and(|c| c.is_ascii_digit()) {
            return bad("a token starts with a digit");
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return bad("only letters, digits, '_' and '/' are allowed");
        }
    }
    Ok(())
}

/// A namespace in canonical form: absolute, no trailing slash (`/` for the root).
pub fn canonical_namespace(ns: &str) -> Result<String, GlueError> {
    let ns = if ns.starts_with('/') {
        ns.to_string()
    } else {
        format!("/{ns}")
    };
    let ns = if ns.len() > 1 {
        ns.trim_end_matches('/').to_string()
    } else {
        ns
    };
    check(&ns)?;
    Ok(ns)
}

/// Checks a node base name.
pub fn check_node_name(name: &str) -> Result<(), GlueError> {
    if name.contains('/') {
        return Err(GlueError::Name {
            name: name.into(),
            reason: "a node name has no '/'".into(),
        });
    }
    check(name)
}

/// Resolves `name` for node `node` in namespace `ns` to a fully qualified name.
pub fn resolve(name: &str, ns: &str, node: &str) -> Result<String, GlueError> {
    let full = if name.starts_with('/') {
        name.to_string()
    } else if let Some(rest) = name.strip_prefix('~') {
        let base = if ns == "/" {
            format!("/{node}")
        } else {
            format!("{ns}/{node}")
        };
        format!(
            "{base}{}",
            if rest.is_empty() || rest.starts_with('/') {
                rest.to_string()
            } else {
                format!("/{rest}")
            }
        )
    } else if ns == "/" {
        format!("/{name}")
    } else {
        format!("{ns}/{name}")
    };
    check(&full)?;
    Ok(full)
}

/// Resolves and then applies the first matching remapping rule.
pub fn resolve_remapped(
    name: &str,
    ns: &str,
    node: &str,
    remaps: &[Remap],
) -> Result<String, GlueError> {
    let full = resolve(name, ns, node)?;
    for r in remaps {
        if r.node.as_deref().is_some_and(|n| n != node) {
            continue;
        }
        if resolve(&r.from, ns, node)? == full {
            return resolve(&r.to, ns, node);
        }
    }
    Ok(full)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution() {
        assert_eq!(resolve("odom", "/robot1", "sim").unwrap(), "/robot1/odom");
        assert_eq!(resolve("odom", "/", "sim").unwrap(), "/odom");
        assert_eq!(resolve("/clock", "/robot1", "sim").unwrap(), "/clock");
        assert_eq!(
            resolve("~/status", "/robot1", "sim").unwrap(),
            "/robot1/sim/status"
        );
        assert_eq!(resolve("~", "/", "sim").unwrap(), "/sim");
        assert_eq!(
            resolve("rtls/pose", "/a/b", "loc").unwrap(),
            "/a/b/rtls/pose"
        );
        assert!(resolve("bad name", "/", "n").is_err());
        assert!(resolve("a//b", "/", "n").is_err());
        assert!(resolve("1abc", "/", "n").is_err());
        assert_eq!(canonical_namespace("robot1/").unwrap(), "/robot1");
        assert_eq!(canonical_namespace("/").unwrap(), "/");
        assert!(check_node_name("a/b").is_err());
    }

    #[test]
    fn remapping() {
        let remaps = vec![
            Remap {
                node: Some("other".into()),
                from: "scan".into(),
                to: "nope".into(),
            },
            Remap {
                node: None,
                from: "scan".into(),
                to: "front/scan".into(),
            },
            Remap {
                node: None,
                from: "/robot1/odom".into(),
                to: "/odom_all".into(),
            },
            Remap {
                node: None,
                from: "scan".into(),
                to: "second".into(),
            },
        ];
        assert_eq!(
            resolve_remapped("scan", "/robot1", "sim", &remaps).unwrap(),
            "/robot1/front/scan"
        );
        assert_eq!(
            resolve_remapped("odom", "/robot1", "sim", &remaps).unwrap(),
            "/odom_all"
        );
        assert_eq!(
            resolve_remapped("odom", "/robot2", "sim", &remaps).unwrap(),
            "/robot2/odom"
        );
        assert_eq!(
            resolve_remapped("scan", "/robot1", "other", &remaps).unwrap(),
            "/robot1/nope"
        );
    }
}
