//! The `.msg`/`.srv` files are the source of truth: every Rust mirror of a type defined in
//! `msgs/ros/*` must have the same fields, in the same order, with the same types, and the
//! same constants. A drift in either direction fails here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use multibot_msgs::registry;

#[derive(Debug, Default, PartialEq)]
struct Parsed {
    fields: Vec<(String, String)>,
    constants: Vec<(String, i64)>,
}

/// `.msg` type -> rclpy notation (`float64[]` -> `sequence<double>`).
fn idl_type(pkg: &str, t: &str) -> String {
    if let Some(base) = t.strip_suffix("[]") {
        return format!("sequence<{}>", idl_type(pkg, base));
    }
    if let Some(open) = t.find('[') {
        let (base, rest) = t.split_at(open);
        let inner = &rest[1..rest.len() - 1];
        if let Some(bound) = inner.strip_prefix("<=") {
            return format!("sequence<{}, {}>", idl_type(pkg, base), bound);
        }
        return format!("{}[{}]", idl_type(pkg, base), inner);
    }
    match t {
        "float64" => "double".into(),
        "float32" => "float".into(),
        "bool" => "boolean".into(),
        "byte" => "octet".into(),
        "char" => "uint8".into(),
        "string" | "int8" | "uint8" | "int16" | "uint16" | "int32" | "uint32" | "int64"
        | "uint64" => t.into(),
        "Header" => "std_msgs/Header".into(),
        _ if t.contains('/') => t.into(),
        _ => format!("{pkg}/{t}"),
    }
}

fn parse_section(pkg: &str, text: &str) -> Parsed {
    let mut out = Parsed::default();
    for line in text.lines() {
        let line = line.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        let (ty, rest) = line.split_once(char::is_whitespace).expect("type and name");
        let rest = rest.trim();
        if let Some((name, value)) = rest.split_once('=') {
            let v: i64 = value.trim().parse().expect("integer constant");
            out.constants.push((name.trim().to_string(), v));
        } else {
            let name = rest.split_whitespace().next().unwrap();
            out.fields.push((name.to_string(), idl_type(pkg, ty)));
        }
    }
    out
}

fn ros_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("ros")
}

/// Every message in the interface packages: `pkg/Name` (services as `pkg/Name_Request` ...).
fn parse_all() -> BTreeMap<String, Parsed> {
    let mut all = BTreeMap::new();
    for pkg in std::fs::read_dir(ros_dir()).unwrap() {
        let pkg = pkg.unwrap().path();
        let pkg_name = pkg.file_name().unwrap().to_str().unwrap().to_string();
        for (sub, ext) in [("msg", "msg"), ("srv", "srv")] {
            let Ok(entries) = std::fs::read_dir(pkg.join(sub)) else {
                continue;
            };
            for e in entries {
                let path = e.unwrap().path();
                if path.extension().and_then(|x| x.to_str()) != Some(ext) {
                    continue;
                }
                let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
                let text = std::fs::read_to_string(&path).unwrap();
                if ext == "msg" {
                    all.insert(
                        format!("{pkg_name}/{stem}"),
                        parse_section(&pkg_name, &text),
                    );
                } else {
                    let mut parts = text.split("\n---");
                    let req = parts.next().unwrap();
                    let resp = parts.next().expect("a .srv has a --- separator");
                    all.insert(
                        format!("{pkg_name}/{stem}_Request"),
                        parse_section(&pkg_name, req),
                    );
                    all.insert(
                        format!("{pkg_name}/{stem}_Response"),
                        parse_section(&pkg_name, resp),
                    );
                }
            }
        }
    }
    all
}

fn mirrors() -> BTreeMap<String, Vec<(String, String)>> {
    let mut m = BTreeMap::new();
    for d in registry::messages() {
        m.insert(
            d.full_name,
            d.fields
                .into_iter()
                .map(|f| (f.name.to_string(), f.ros_type))
                .collect(),
        );
    }
    for s in registry::services() {
        let f = |v: Vec<multibot_msgs::FieldDesc>| -> Vec<(String, String)> {
            v.into_iter()
                .map(|f| (f.name.to_string(), f.ros_type))
                .collect()
        };
        m.insert(format!("{}_Request", s.full_name), f(s.request));
        m.insert(format!("{}_Response", s.full_name), f(s.response));
    }
    m
}

#[test]
fn every_file_type_has_an_identical_mirror() {
    let files = parse_all();
    assert!(
        files.contains_key("multibot_msgs/GameState"),
        "interface package not found"
    );
    assert!(files.contains_key("tf2_msgs/TFMessage"));
    let mirrors = mirrors();
    let mut problems = Vec::new();
    for (name, parsed) in &files {
        match mirrors.get(name) {
            None => problems.push(format!("{name}: no Rust mirror")),
            Some(fields) if *fields != parsed.fields => problems.push(format!(
                "{name}: fields differ\n  .msg: {:?}\n  Rust: {:?}",
                parsed.fields, fields
            )),
            Some(_) => {}
        }
    }
    // Every mirrored multibot_msgs type has a file.
    for name in mirrors.keys().filter(|n| n.starts_with("multibot_msgs/")) {
        if !files.contains_key(name) {
            problems.push(format!("{name}: mirror without a .msg/.srv file"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn constants_match_the_files() {
    let files = parse_all();
    let mut from_files: Vec<(String, String, i64)> = files
        .iter()
        .filter(|(n, _)| n.starts_with("multibot_msgs/"))
        .flat_map(|(n, p)| {
            let short = n.trim_start_matches("multibot_msgs/").to_string();
            p.constants
                .iter()
                .map(move |(c, v)| (short.clone(), c.clone(), *v))
        })
        .collect();
    let mut from_rust: Vec<(String, String, i64)> = multibot_msgs::multibot_msgs::constants()
        .into_iter()
        .map(|(m, c, v)| (m.to_string(), c.to_string(), v))
        .collect();
    from_files.sort();
    from_rust.sort();
    assert_eq!(from_files, from_rust);
}

#[test]
fn parser_maps_types_like_rosidl() {
    assert_eq!(idl_type("p", "float64[]"), "sequence<double>");
    assert_eq!(idl_type("p", "float64[36]"), "double[36]");
    assert_eq!(idl_type("p", "Header"), "std_msgs/Header");
    assert_eq!(idl_type("p", "Foo[]"), "sequence<p/Foo>");
    assert_eq!(idl_type("p", "geometry_msgs/Point"), "geometry_msgs/Point");
    let p = parse_section(
        "p",
        "uint8 A = 3  # c\nfloat32 x # comment\n# only\nstring s\n",
    );
    assert_eq!(p.constants, vec![("A".to_string(), 3)]);
    assert_eq!(
        p.fields,
        vec![("x".into(), "float".into()), ("s".into(), "string".into())]
    );
}
