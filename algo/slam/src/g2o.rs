//! Reading and writing pose graphs in the g2o text format: `VERTEX_SE2 id x y theta`,
//! `EDGE_SE2 from to dx dy dtheta i11 i12 i13 i22 i23 i33` (the upper triangle of the
//! information matrix, row by row) and `FIX id`. Other lines are refused, except comments
//! (`#`) and blank lines.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Matrix3;

use crate::error::{Result, SlamError};
use crate::graph::{EdgeKind, PoseGraph};
use crate::se2::{pose, to_vector};

/// A graph read from g2o, with the file's vertex ids (`file_ids[node]`).
#[derive(Debug, Clone)]
pub struct G2oGraph {
    /// The graph; node `k` is the k-th vertex in the file.
    pub graph: PoseGraph,
    /// The file's id of each node.
    pub file_ids: Vec<i64>,
}

/// Parses g2o text (`path` names the source in errors). Edges between vertices whose file
/// ids differ by one are [`EdgeKind::Odometry`], the others [`EdgeKind::LoopClosure`].
pub fn parse_g2o(text: &str, path: &str) -> Result<G2oGraph> {
    let mut graph = PoseGraph::new();
    let mut ids: HashMap<i64, usize> = HashMap::new();
    let mut file_ids = Vec::new();
    let mut fixes = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let err = |reason: String| SlamError::Parse {
            path: path.to_string(),
            line: k + 1,
            reason,
        };
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut it = line.split_whitespace();
        let tag = it.next().unwrap_or("");
        let rest: Vec<&str> = it.collect();
        let nums = |n: usize| -> Result<Vec<f64>> {
            if rest.len() != n {
                return Err(err(format!("{tag} needs {n} fields, got {}", rest.len())));
            }
            rest.iter()
                .map(|s| {
                    s.parse::<f64>()
                        .map_err(|_| err(format!("not a number: `{s}`")))
                        .and_then(|v| {
                            if v.is_finite() {
                                Ok(v)
                            } else {
                                Err(err(format!("non-finite number `{s}`")))
                            }
                        })
                })
                .collect()
        };
        let id_of = |s: &str| -> Result<i64> {
            s.parse::<i64>()
                .map_err(|_| err(format!("not a vertex id: `{s}`")))
        };
        match tag {
            "VERTEX_SE2" => {
                let v = nums(4)?;
                let id = id_of(rest[0])?;
                if ids.contains_key(&id) {
                    return Err(err(format!("vertex {id} defined twice")));
                }
                let n = graph.add_node(pose(v[1], v[2], v[3]))?;
                ids.insert(id, n);
                file_ids.push(id);
            }
            "EDGE_SE2" => {
                let v = nums(11)?;
                let (a, b) = (id_of(rest[0])?, id_of(rest[1])?);
                let node = |id: i64| {
                    ids.get(&id)
                        .copied()
                        .ok_or_else(|| err(format!("edge refers to unknown vertex {id}")))
                };
                let (na, nb) = (node(a)?, node(b)?);
                let i = Matrix3::new(v[5], v[6], v[7], v[6], v[8], v[9], v[7], v[9], v[10]);
                let kind = if (a - b).abs() == 1 {
                    EdgeKind::Odometry
                } else {
                    EdgeKind::LoopClosure
                };
                let e = graph
                    .add_edge(na, nb, pose(v[2], v[3], v[4]), i, kind)
                    .map_err(|e| err(e.to_string()))?;
                graph.set_robust(e, false)?;
            }
            "FIX" => {
                for s in &rest {
                    fixes.push((id_of(s)?, k + 1));
                }
            }
            _ => return Err(err(format!("unsupported record `{tag}`"))),
        }
    }
    for (id, line) in fixes {
        let n = ids.get(&id).copied().ok_or_else(|| SlamError::Parse {
            path: path.to_string(),
            line,
            reason: format!("FIX of unknown vertex {id}"),
        })?;
        graph.set_fixed(n, true)?;
    }
    Ok(G2oGraph { graph, file_ids })
}

/// Reads a g2o file.
pub fn read_g2o(path: &Path) -> Result<G2oGraph> {
    let text = std::fs::read_to_string(path).map_err(|source| SlamError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_g2o(&text, &path.display().to_string())
}

/// The g2o text of a graph (node ids as vertex ids; numbers with 17 significant digits, so
/// parsing gives back the same values).
pub fn to_g2o(graph: &PoseGraph) -> String {
    let mut s = String::new();
    for (k, p) in graph.poses().iter().enumerate() {
        let v = to_vector(p);
        let _ = writeln!(s, "VERTEX_SE2 {k} {:e} {:e} {:e}", v.x, v.y, v.z);
    }
    for e in graph.edges() {
        let v = to_vector(&e.measurement);
        let i = &e.information;
        let _ = writeln!(
            s,
            "EDGE_SE2 {} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            e.from,
            e.to,
            v.x,
            v.y,
            v.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)]
        );
    }
    for k in 0..graph.len() {
        if graph.is_fixed(k) {
            let _ = writeln!(s, "FIX {k}");
        }
    }
    s
}

/// Writes a graph as a g2o file.
pub fn write_g2o(graph: &PoseGraph, path: &Path) -> Result<()> {
    multibot_files::write_atomic(path, to_g2o(graph).as_bytes()).map_err(|source| SlamError::Io {
        path: path.display().to_string(),
        source,
    })
}
