//! Build-time extraction of a node's parameter descriptions from its config's doc comments.
//!
//! A node's parameters are the fields of its serde config struct, nested structs giving
//! dotted names (`multibot_ros::params::flatten`). Their documentation lives in the doc
//! comments, which do not exist at run time; a node's `build.rs` calls [`write()`], which
//! parses the config's source (and the sources of the crates its nested config types come
//! from) with `syn`, walks the fields from the root struct as `flatten` does, and writes
//! `PARAM_DOCS: &[(&str, &str)]` (dotted name, description) into `OUT_DIR`. A field without
//! a doc comment of its own shares the one above it (the configs document a group of
//! fields once: `/// Laser mount (m, m, rad)` over `laser_x`, `laser_y`, `laser_yaw`); the
//! doc of a nested struct's field is kept as the context of its sub-parameters.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One field of a struct.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    /// The last path segment of its type (`LocalCostmapConfig`, `f64`, `Vec`).
    ty: String,
    doc: String,
}

fn doc_of(attrs: &[syn::Attribute]) -> String {
    let lines: Vec<String> = attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value().trim().to_string()),
                _ => None,
            },
            _ => None,
        })
        .collect();
    lines
        .iter()
        .filter(|l| !l.is_empty())
        .cloned()
        .collect::<Vec<_>>()
        .join(" ")
}

fn serde_skipped(attrs: &[syn::Attribute]) -> bool {
    let mut skip = false;
    for a in attrs.iter().filter(|a| a.path().is_ident("serde")) {
        let _ = a.parse_nested_meta(|m| {
            if m.path.is_ident("skip") || m.path.is_ident("skip_serializing") {
                skip = true;
            }
            // Consume any value (`rename = "x"`, `default = "f"`).
            if m.input.peek(syn::Token![=]) {
                let _: syn::Expr = m.value()?.parse()?;
            }
            Ok(())
        });
    }
    skip
}

fn last_segment(ty: &syn::Type) -> String {
    match ty {
        syn::Type::Path(p) => p
            .path
            .segments
            .last()
            .map(|s| s.ident.to_string())
            .unwrap_or_default(),
        _ => String::new(),
    }
}

fn collect(items: &[syn::Item], out: &mut BTreeMap<String, Vec<Field>>) {
    for item in items {
        match item {
            syn::Item::Struct(s) => {
                let syn::Fields::Named(named) = &s.fields else {
                    continue;
                };
                let mut fields = Vec::new();
                let mut previous = String::new();
                for f in &named.named {
                    if serde_skipped(&f.attrs) {
                        continue;
                    }
                    let mut doc = doc_of(&f.attrs);
                    if doc.is_empty() {
                        doc.clone_from(&previous);
                    }
                    previous.clone_from(&doc);
                    fields.push(Field {
                        name: f.ident.as_ref().map(|i| i.to_string()).unwrap_or_default(),
                        ty: last_segment(&f.ty),
                        doc,
                    });
                }
                // The first definition found wins (the node's own sources come first).
                out.entry(s.ident.to_string()).or_insert(fields);
            }
            syn::Item::Mod(m) => {
                if let Some((_, items)) = &m.content {
                    collect(items, out);
                }
            }
            _ => {}
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// What [`extract`] finds: (dotted name, description) of every parameter, and the files read.
pub type Extracted = (Vec<(String, String)>, Vec<PathBuf>);

/// (dotted name, description) of every parameter of `root` (a struct in `root_file`), its
/// nested config types looked up in `root_file` first, then in the `.rs` files under
/// `search` (in order). Errors name the file that does not parse.
pub fn extract(root_file: &Path, root: &str, search: &[PathBuf]) -> Result<Extracted, String> {
    let mut files = vec![root_file.to_path_buf()];
    for d in search {
        rust_files(d, &mut files);
    }
    let mut structs = BTreeMap::new();
    for f in &files {
        let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
        let parsed = syn::parse_file(&text).map_err(|e| format!("{}: {e}", f.display()))?;
        // The root file's structs take precedence over any same-named one elsewhere.
        collect(&parsed.items, &mut structs);
    }
    let mut out = Vec::new();
    fn walk(
        prefix: &str,
        context: &str,
        name: &str,
        structs: &BTreeMap<String, Vec<Field>>,
        depth: usize,
        out: &mut Vec<(String, String)>,
    ) {
        let Some(fields) = structs.get(name) else {
            return;
        };
        for f in fields {
            let dotted = if prefix.is_empty() {
                f.name.clone()
            } else {
                format!("{prefix}.{}", f.name)
            };
            if depth < 8 && f.ty != name && structs.contains_key(&f.ty) && is_config(&f.ty) {
                let ctx = join(context, &f.doc);
                walk(&dotted, &ctx, &f.ty, structs, depth + 1, out);
            } else {
                let doc = if context.is_empty() {
                    f.doc.clone()
                } else if f.doc.is_empty() {
                    context.to_string()
                } else {
                    format!("{} ({})", f.doc, context.trim_end_matches('.'))
                };
                out.push((dotted, doc));
            }
        }
    }
    if !structs.contains_key(root) {
        return Err(format!("no struct {root} in {}", root_file.display()));
    }
    walk("", "", root, &structs, 0, &mut out);
    Ok((out, files))
}

/// Nested config types are structs of their own; scalar and container types are not.
fn is_config(ty: &str) -> bool {
    !matches!(
        ty,
        "String"
            | "Vec"
            | "Option"
            | "bool"
            | "f64"
            | "f32"
            | "u8"
            | "u16"
            | "u32"
            | "u64"
            | "usize"
            | "i8"
            | "i16"
            | "i32"
            | "i64"
            | "isize"
    )
}

fn join(a: &str, b: &str) -> String {
    match (a.is_empty(), b.is_empty()) {
        (true, _) => b.to_string(),
        (_, true) => a.to_string(),
        _ => format!("{} {}", a.trim_end_matches('.'), b),
    }
}

/// For a node's `build.rs`: writes `OUT_DIR/<out_name>` with
/// `pub const PARAM_DOCS: &[(&str, &str)]` for struct `root` of `root_file` (paths relative
/// to the crate's manifest directory), and tells cargo to rerun when a source changes.
///
/// # Panics
/// When a file does not parse or the root struct is missing (the build fails with it).
pub fn write(root_file: &str, root: &str, search: &[&str], out_name: &str) {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("run by cargo"));
    let search: Vec<PathBuf> = search.iter().map(|s| manifest.join(s)).collect();
    let (docs, files) = extract(&manifest.join(root_file), root, &search)
        .unwrap_or_else(|e| panic!("parameter docs: {e}"));
    let mut code = String::from(
        "/// (parameter, description) of every parameter, from the config's doc comments \
         (generated by multibot-paramdoc).\npub const PARAM_DOCS: &[(&str, &str)] = &[\n",
    );
    for (name, doc) in &docs {
        let _ = writeln!(code, "    ({name:?}, {doc:?}),");
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("run by cargo")).join(out_name);
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    for f in files {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    for d in search {
        println!("cargo:rerun-if-changed={}", d.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_fields_get_dotted_names_and_grouped_fields_share_their_doc() {
        let dir = std::env::temp_dir().join(format!("paramdoc-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("dep")).unwrap();
        std::fs::write(
            dir.join("config.rs"),
            r#"
            /// The node.
            pub struct Config {
                /// Laser mount (m, m).
                pub laser_x: f64,
                pub laser_y: f64,
                /// The planner.
                pub planner: PlannerConfig,
                #[serde(skip)]
                pub derived: f64,
                /// Robot names.
                pub names: Vec<String>,
            }
            "#,
        )
        .unwrap();
        std::fs::write(
            dir.join("dep/lib.rs"),
            r#"
            mod inner {
                pub struct PlannerConfig {
                    /// Top speed (m/s); 0.3.
                    pub max_speed: f64,
                    #[serde(skip)]
                    pub cache: Vec<f64>,
                }
            }
            "#,
        )
        .unwrap();
        let (docs, files) = extract(&dir.join("config.rs"), "Config", &[dir.join("dep")]).unwrap();
        assert_eq!(files.len(), 2);
        let map: BTreeMap<_, _> = docs.into_iter().collect();
        assert_eq!(map["laser_x"], "Laser mount (m, m).");
        assert_eq!(map["laser_y"], "Laser mount (m, m).");
        assert_eq!(
            map["planner.max_speed"],
            "Top speed (m/s); 0.3. (The planner)"
        );
        assert!(!map.contains_key("derived") && !map.contains_key("planner.cache"));
        assert_eq!(map["names"], "Robot names.");
        assert_eq!(map.len(), 4);
        assert!(extract(&dir.join("config.rs"), "Missing", &[]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
