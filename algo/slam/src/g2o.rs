//! Reading and writing 2D pose graphs in the three text formats the public benchmarks come
//! in ([`Format`]):
//!
//! - **g2o**: `VERTEX_SE2 id x y theta`, `EDGE_SE2 from to dx dy dtheta i11 i12 i13 i22 i23
//!   i33` (the upper triangle of the information matrix, row by row) and `FIX id`;
//! - **TORO**: `VERTEX2 id x y theta`, `EDGE2 from to dx dy dtheta I11 I12 I22 I33 I13 I23`
//!   (the information matrix in TORO's order: xx, xy, yy, tt, xt, yt) and `EQUIV a b`
//!   (kept in [`G2oGraph::equivalences`], not applied);
//! - **iSAM**: `ODOMETRY from to dx dy dtheta r11 r12 r13 r22 r23 r33` and `EDGE2` (a loop
//!   closure, same fields), with the upper triangle of the *square-root* information matrix
//!   `R` (information = R^T R), row by row, and no vertices: poses start from the odometry
//!   chained from the first one, which is held fixed (as iSAM's prior on it does).
//!
//! Landmarks: g2o `VERTEX_XY id x y` and `EDGE_SE2_XY pose point dx dy i11 i12 i22` (the
//! point in the pose's frame, the upper triangle of its 2 x 2 information), iSAM
//! `LANDMARK pose point dx dy r11 r12 r22` (square-root information; points numbered apart
//! from poses, each starting at its first observation). TORO has no landmark records.
//! Comments (`#`) and blank lines are
//! skipped; anything else, a short or non-numeric record, a non-finite number, a duplicate
//! vertex or an edge to an unknown one is an error naming the file and the line, never a
//! panic.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Matrix3;

use crate::error::{Result, SlamError};
use crate::graph::{EdgeKind, PoseGraph};
use crate::se2::{pose, to_vector, Se2};

/// A pose-graph text format (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// g2o: `VERTEX_SE2`, `EDGE_SE2`, `FIX`.
    G2o,
    /// TORO: `VERTEX2`, `EDGE2` (information in TORO's order).
    Toro,
    /// iSAM: `ODOMETRY`, `EDGE2` (square-root information), no vertices.
    Isam,
    /// iSAM records whose six (three for `LANDMARK`) noise numbers are the upper triangle
    /// of the *covariance*, as GTSAM's `load2D` reads the iSAM-style files in its data
    /// folder (`w20000.txt`, `victoria_park.txt`: its guess for a diagonal in this order).
    /// Never detected: name it (`isam-cov`).
    IsamCovariance,
}

impl Format {
    /// The format of `text` from its records: `VERTEX_SE2`/`EDGE_SE2` is g2o, `ODOMETRY` or
    /// `LANDMARK` (or `EDGE2` without any vertex) iSAM, `VERTEX2` TORO; `None` if no record
    /// says.
    pub fn detect(text: &str) -> Option<Format> {
        let mut edge2 = false;
        for line in text.lines() {
            match line.split_whitespace().next() {
                Some("VERTEX_SE2" | "EDGE_SE2" | "VERTEX_XY" | "EDGE_SE2_XY" | "FIX") => {
                    return Some(Format::G2o)
                }
                Some("ODOMETRY" | "LANDMARK") => return Some(Format::Isam),
                Some("VERTEX2") => return Some(Format::Toro),
                Some("EDGE2") => edge2 = true,
                _ => {}
            }
        }
        edge2.then_some(Format::Isam)
    }

    /// `g2o`, `toro`, `isam` or `isam-cov`.
    pub fn name(self) -> &'static str {
        match self {
            Format::G2o => "g2o",
            Format::Toro => "toro",
            Format::Isam => "isam",
            Format::IsamCovariance => "isam-cov",
        }
    }

    /// The format called `name` ([`Format::name`]).
    pub fn from_name(name: &str) -> Option<Format> {
        [
            Format::G2o,
            Format::Toro,
            Format::Isam,
            Format::IsamCovariance,
        ]
        .into_iter()
        .find(|f| f.name() == name)
    }
}

/// The information matrix from TORO's `I11 I12 I22 I33 I13 I23`.
fn toro_information(v: &[f64]) -> Matrix3<f64> {
    Matrix3::new(v[0], v[1], v[4], v[1], v[2], v[5], v[4], v[5], v[3])
}

/// The information matrix `R^T R` from iSAM's square-root entries `r11 r12 r13 r22 r23 r33`.
fn isam_information(v: &[f64]) -> Matrix3<f64> {
    let r = Matrix3::new(v[0], v[1], v[2], 0.0, v[3], v[4], 0.0, 0.0, v[5]);
    r.transpose() * r
}

/// iSAM's square-root entries of `information` (upper Cholesky factor), or `None` if it is
/// not positive definite.
fn isam_sqrt(information: &Matrix3<f64>) -> Option<[f64; 6]> {
    let l = nalgebra::Cholesky::new(*information)?.l();
    let r = l.transpose();
    Some([
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 2)],
    ])
}

/// A graph read from g2o, with the file's vertex ids (`file_ids[node]`).
#[derive(Debug, Clone)]
pub struct G2oGraph {
    /// The graph; node `k` is the k-th vertex in the file.
    pub graph: PoseGraph,
    /// The file's id of each node.
    pub file_ids: Vec<i64>,
    /// The file's id of each landmark (`point_file_ids[point]`).
    pub point_file_ids: Vec<i64>,
    /// TORO `EQUIV a b` records, as node pairs: the file says the two poses are one place.
    /// Read and kept, not applied: the public sets that have them (W10000) carry the same
    /// constraint as an `EDGE2` between the two, and GTSAM and iSAM ignore them too, so the
    /// published optima are of the graph without them.
    pub equivalences: Vec<(usize, usize)>,
}

/// The records of a pose-graph text: (0-based line index, whitespace-separated fields, at
/// least one), blank lines and `#` comments skipped.
fn records(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(k, line)| {
        let line = line.trim();
        (!line.is_empty() && !line.starts_with('#')).then(|| (k, line.split_whitespace().collect()))
    })
}

/// Parses g2o text (`path` names the source in errors). Edges between vertices whose file
/// ids differ by one are [`EdgeKind::Odometry`], the others [`EdgeKind::LoopClosure`].
pub fn parse_g2o(text: &str, path: &str) -> Result<G2oGraph> {
    parse_graph(text, path, Format::G2o)
}

/// Parses a pose graph in `format` (`path` names the source in errors). TORO and g2o edges
/// between vertices whose file ids differ by one are odometry, the others loop closures;
/// iSAM's `ODOMETRY` records are odometry and its `EDGE2` loop closures.
pub fn parse_graph(text: &str, path: &str, format: Format) -> Result<G2oGraph> {
    match format {
        Format::Isam => return parse_isam(text, path, false),
        Format::IsamCovariance => return parse_isam(text, path, true),
        _ => {}
    }
    let (vertex, edge) = match format {
        Format::G2o => ("VERTEX_SE2", "EDGE_SE2"),
        _ => ("VERTEX2", "EDGE2"),
    };
    let mut graph = PoseGraph::new();
    let mut ids: HashMap<i64, usize> = HashMap::new();
    let mut file_ids = Vec::new();
    let mut point_ids: HashMap<i64, usize> = HashMap::new();
    let mut point_file_ids = Vec::new();
    let mut fixes = Vec::new();
    let mut equivalences = Vec::new();
    for (k, fields) in records(text) {
        let err = |reason: String| SlamError::Parse {
            path: path.to_string(),
            line: k + 1,
            reason,
        };
        let (tag, rest) = (fields[0], fields[1..].to_vec());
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
            t if t == vertex => {
                let v = nums(4)?;
                let id = id_of(rest[0])?;
                if ids.contains_key(&id) {
                    return Err(err(format!("vertex {id} defined twice")));
                }
                let n = graph.add_node(pose(v[1], v[2], v[3]))?;
                ids.insert(id, n);
                file_ids.push(id);
            }
            t if t == edge => {
                let v = nums(11)?;
                let (a, b) = (id_of(rest[0])?, id_of(rest[1])?);
                let node = |id: i64| {
                    ids.get(&id)
                        .copied()
                        .ok_or_else(|| err(format!("edge refers to unknown vertex {id}")))
                };
                let (na, nb) = (node(a)?, node(b)?);
                let i = match format {
                    Format::G2o => {
                        Matrix3::new(v[5], v[6], v[7], v[6], v[8], v[9], v[7], v[9], v[10])
                    }
                    _ => toro_information(&v[5..]),
                };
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
            "EQUIV" if format == Format::Toro => {
                if rest.len() != 2 {
                    return Err(err(format!("EQUIV needs 2 fields, got {}", rest.len())));
                }
                let node = |s: &str| -> Result<usize> {
                    let id = id_of(s)?;
                    ids.get(&id)
                        .copied()
                        .ok_or_else(|| err(format!("EQUIV of unknown vertex {id}")))
                };
                equivalences.push((node(rest[0])?, node(rest[1])?));
            }
            "FIX" if format == Format::G2o => {
                for s in &rest {
                    fixes.push((id_of(s)?, k + 1));
                }
            }
            "VERTEX_XY" if format == Format::G2o => {
                let v = nums(3)?;
                let id = id_of(rest[0])?;
                if ids.contains_key(&id) || point_ids.contains_key(&id) {
                    return Err(err(format!("vertex {id} defined twice")));
                }
                let pt = graph.add_point(nalgebra::Vector2::new(v[1], v[2]))?;
                point_ids.insert(id, pt);
                point_file_ids.push(id);
            }
            "EDGE_SE2_XY" if format == Format::G2o => {
                let v = nums(7)?;
                let (a, b) = (id_of(rest[0])?, id_of(rest[1])?);
                let na = ids
                    .get(&a)
                    .copied()
                    .ok_or_else(|| err(format!("landmark edge from unknown pose vertex {a}")))?;
                let nb = point_ids
                    .get(&b)
                    .copied()
                    .ok_or_else(|| err(format!("landmark edge to unknown point vertex {b}")))?;
                let info = nalgebra::Matrix2::new(v[4], v[5], v[5], v[6]);
                graph
                    .add_point_edge(na, nb, nalgebra::Vector2::new(v[2], v[3]), info)
                    .map_err(|e| err(e.to_string()))?;
            }
            "VERTEX_XY" | "EDGE_SE2_XY" | "LANDMARK" => {
                return Err(err(format!(
                    "`{tag}`: a landmark record in a {} file (TORO has none)",
                    format.name()
                )))
            }
            _ => {
                return Err(err(format!(
                    "unsupported record `{tag}` in a {} file",
                    format.name()
                )))
            }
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
    if format == Format::Toro && !graph.is_empty() {
        // TORO has no FIX record: the first vertex holds the gauge.
        graph.set_fixed(0, true)?;
    }
    Ok(G2oGraph {
        graph,
        file_ids,
        point_file_ids,
        equivalences,
    })
}

/// An iSAM `LANDMARK` record: its line, pose id, point id, measurement and information.
type Mark = (
    usize,
    i64,
    i64,
    nalgebra::Vector2<f64>,
    nalgebra::Matrix2<f64>,
);

/// iSAM text: edges only; vertices appear in the order their ids are first met and start
/// from the odometry chained from the first (fixed, at the origin).
fn parse_isam(text: &str, path: &str, covariance: bool) -> Result<G2oGraph> {
    struct Rec {
        line: usize,
        from: i64,
        to: i64,
        delta: Se2,
        information: Matrix3<f64>,
        kind: EdgeKind,
    }
    let mut recs = Vec::new();
    // LANDMARK records: (line, pose id, point id, measurement, information).
    let mut marks: Vec<Mark> = Vec::new();
    for (k, fields) in records(text) {
        let err = |reason: String| SlamError::Parse {
            path: path.to_string(),
            line: k + 1,
            reason,
        };
        let tag = fields[0];
        let kind = match tag {
            "ODOMETRY" => EdgeKind::Odometry,
            "EDGE2" => EdgeKind::LoopClosure,
            "LANDMARK" => {
                if fields.len() != 8 {
                    return Err(err(format!(
                        "LANDMARK needs 7 fields, got {}",
                        fields.len() - 1
                    )));
                }
                let id = |s: &str| {
                    s.parse::<i64>()
                        .map_err(|_| err(format!("not a vertex id: `{s}`")))
                };
                let mut v = [0.0; 5];
                for (o, s) in v.iter_mut().zip(&fields[3..]) {
                    *o = s
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(format!("not a finite number: `{s}`")))?;
                }
                let info = if covariance {
                    nalgebra::Matrix2::new(v[2], v[3], v[3], v[4])
                        .try_inverse()
                        .filter(|i| i.iter().all(|x| x.is_finite()))
                        .ok_or_else(|| err("covariance not invertible".into()))?
                } else {
                    let r = nalgebra::Matrix2::new(v[2], v[3], 0.0, v[4]);
                    r.transpose() * r
                };
                marks.push((
                    k + 1,
                    id(fields[1])?,
                    id(fields[2])?,
                    nalgebra::Vector2::new(v[0], v[1]),
                    info,
                ));
                continue;
            }
            _ => return Err(err(format!("unsupported record `{tag}` in an isam file"))),
        };
        if fields.len() != 12 {
            return Err(err(format!(
                "{tag} needs 11 fields, got {}",
                fields.len() - 1
            )));
        }
        let id = |s: &str| {
            s.parse::<i64>()
                .map_err(|_| err(format!("not a vertex id: `{s}`")))
        };
        let mut v = [0.0; 9];
        for (o, s) in v.iter_mut().zip(&fields[3..]) {
            *o = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("not a finite number: `{s}`")))?;
        }
        let information = if covariance {
            let c = &v[3..];
            Matrix3::new(c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5])
                .try_inverse()
                .filter(|i| i.iter().all(|x| x.is_finite()))
                .ok_or_else(|| err("covariance not invertible".into()))?
        } else {
            isam_information(&v[3..])
        };
        recs.push(Rec {
            line: k + 1,
            from: id(fields[1])?,
            to: id(fields[2])?,
            delta: pose(v[0], v[1], v[2]),
            information,
            kind,
        });
    }
    let mut graph = PoseGraph::new();
    let mut ids: HashMap<i64, usize> = HashMap::new();
    let mut file_ids = Vec::new();
    for r in &recs {
        let err = |reason: String| SlamError::Parse {
            path: path.to_string(),
            line: r.line,
            reason,
        };
        if ids.is_empty() {
            ids.insert(r.from, graph.add_node(Se2::identity())?);
            file_ids.push(r.from);
            graph.set_fixed(0, true)?;
        }
        for (known, new) in [(r.from, r.to), (r.to, r.from)] {
            if ids.contains_key(&known) && !ids.contains_key(&new) {
                // Chain the measurement (or its inverse) from the known end.
                let base = *graph.pose(ids[&known]).expect("known node");
                let p = if new == r.to {
                    base * r.delta
                } else {
                    base * r.delta.inverse()
                };
                ids.insert(new, graph.add_node(p)?);
                file_ids.push(new);
            }
        }
        let (Some(&a), Some(&b)) = (ids.get(&r.from), ids.get(&r.to)) else {
            return Err(err(format!(
                "edge {} -> {} meets no pose seen before (iSAM files grow from the first pose)",
                r.from, r.to
            )));
        };
        if a == b {
            return Err(err(format!("edge from vertex {} to itself", r.from)));
        }
        let e = graph
            .add_edge(a, b, r.delta, r.information, r.kind)
            .map_err(|e| err(e.to_string()))?;
        graph.set_robust(e, false)?;
    }
    // Landmarks: numbered apart from the poses, each placed at its first observation.
    let mut point_ids: HashMap<i64, usize> = HashMap::new();
    let mut point_file_ids = Vec::new();
    for (line, pose_id, point_id, z, info) in marks {
        let err = |reason: String| SlamError::Parse {
            path: path.to_string(),
            line,
            reason,
        };
        let node = *ids
            .get(&pose_id)
            .ok_or_else(|| err(format!("LANDMARK from unknown pose {pose_id}")))?;
        let pt = match point_ids.get(&point_id) {
            Some(&p) => p,
            None => {
                let at = graph.poses()[node] * nalgebra::Point2::from(z);
                let p = graph.add_point(at.coords)?;
                point_ids.insert(point_id, p);
                point_file_ids.push(point_id);
                p
            }
        };
        graph
            .add_point_edge(node, pt, z, info)
            .map_err(|e| err(e.to_string()))?;
    }
    Ok(G2oGraph {
        graph,
        file_ids,
        point_file_ids,
        equivalences: Vec::new(),
    })
}

/// Reads a g2o file.
pub fn read_g2o(path: &Path) -> Result<G2oGraph> {
    read_graph(path, Some(Format::G2o))
}

/// Reads a pose-graph file in `format`, or in the format its records show ([`Format::detect`])
/// when `None`.
pub fn read_graph(path: &Path, format: Option<Format>) -> Result<G2oGraph> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| SlamError::Io {
        path: name.clone(),
        source,
    })?;
    let format = match format.or_else(|| Format::detect(&text)) {
        Some(f) => f,
        None => {
            return Err(SlamError::Parse {
                path: name,
                line: 1,
                reason: "no vertex or edge record: not a g2o, TORO or iSAM pose graph".into(),
            })
        }
    };
    parse_graph(&text, &name, format)
}

/// The TORO text of a graph (fixed nodes are not recorded: TORO holds the first one;
/// landmarks cannot be: [`write_graph`] refuses a graph with any).
pub fn to_toro(graph: &PoseGraph) -> String {
    vertex_edge_lines(graph, "VERTEX2", "EDGE2", |i| {
        [
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 2)],
            i[(1, 2)],
        ]
    })
}

/// The iSAM text of a graph: its edges in order (`ODOMETRY` for odometry edges, `EDGE2` for
/// the others) with square-root information. iSAM files carry no poses: reading one back
/// starts from the chained odometry. An edge whose information is not positive definite
/// cannot be written (an error naming it).
pub fn to_isam(graph: &PoseGraph) -> Result<String> {
    let mut s = String::new();
    for (k, e) in graph.edges().iter().enumerate() {
        let v = to_vector(&e.measurement);
        let r = isam_sqrt(&e.information).ok_or_else(|| {
            SlamError::Singular(format!(
                "edge {k} ({} -> {}): information not positive definite, no square root for iSAM",
                e.from, e.to
            ))
        })?;
        let tag = if e.kind == EdgeKind::Odometry {
            "ODOMETRY"
        } else {
            "EDGE2"
        };
        let _ = writeln!(
            s,
            "{tag} {} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            e.from, e.to, v.x, v.y, v.z, r[0], r[1], r[2], r[3], r[4], r[5]
        );
    }
    for (k, pe) in graph.point_edges().iter().enumerate() {
        let l = nalgebra::Cholesky::new(pe.information).ok_or_else(|| {
            SlamError::Singular(format!(
                "landmark edge {k}: information not positive definite, no square root for iSAM"
            ))
        })?;
        let r = l.l().transpose();
        let _ = writeln!(
            s,
            "LANDMARK {} {} {:e} {:e} {:e} {:e} {:e}",
            pe.pose,
            pe.point,
            pe.measurement.x,
            pe.measurement.y,
            r[(0, 0)],
            r[(0, 1)],
            r[(1, 1)]
        );
    }
    Ok(s)
}

/// Writes a graph as a file in `format`.
pub fn write_graph(graph: &PoseGraph, path: &Path, format: Format) -> Result<()> {
    let text = match format {
        Format::G2o => to_g2o(graph),
        Format::Toro if !graph.points().is_empty() => {
            return Err(SlamError::BadEdge(format!(
                "{}: TORO has no landmark records ({} landmarks)",
                path.display(),
                graph.points().len()
            )))
        }
        Format::Toro => to_toro(graph),
        Format::Isam => to_isam(graph)?,
        Format::IsamCovariance => {
            return Err(SlamError::BadEdge(format!(
                "{}: isam-cov is read only (GTSAM's reading of some files); write isam or g2o",
                path.display()
            )))
        }
    };
    multibot_files::write_atomic(path, text.as_bytes()).map_err(|source| SlamError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Vertex and edge lines of `graph` with these tags, each edge's information as the six
/// numbers `info` picks (g2o and TORO differ only there).
fn vertex_edge_lines(
    graph: &PoseGraph,
    vertex: &str,
    edge: &str,
    info: impl Fn(&Matrix3<f64>) -> [f64; 6],
) -> String {
    let mut s = String::new();
    for (k, p) in graph.poses().iter().enumerate() {
        let v = to_vector(p);
        let _ = writeln!(s, "{vertex} {k} {:e} {:e} {:e}", v.x, v.y, v.z);
    }
    for e in graph.edges() {
        let v = to_vector(&e.measurement);
        let i = info(&e.information);
        let _ = writeln!(
            s,
            "{edge} {} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            e.from, e.to, v.x, v.y, v.z, i[0], i[1], i[2], i[3], i[4], i[5]
        );
    }
    s
}

/// The g2o text of a graph (node ids as vertex ids; numbers with 17 significant digits, so
/// parsing gives back the same values).
pub fn to_g2o(graph: &PoseGraph) -> String {
    let mut s = vertex_edge_lines(graph, "VERTEX_SE2", "EDGE_SE2", |i| {
        [
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    });
    // Landmarks: vertex ids after the poses'.
    let n = graph.len();
    for (k, p) in graph.points().iter().enumerate() {
        let _ = writeln!(s, "VERTEX_XY {} {:e} {:e}", n + k, p.x, p.y);
    }
    for pe in graph.point_edges() {
        let i = &pe.information;
        let _ = writeln!(
            s,
            "EDGE_SE2_XY {} {} {:e} {:e} {:e} {:e} {:e}",
            pe.pose,
            n + pe.point,
            pe.measurement.x,
            pe.measurement.y,
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)]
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
