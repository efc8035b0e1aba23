//! Multiple marching directions on a closed triangle surface: the paper's "virtual input" at
//! sharp convex features (§3.3, "Multiple Normals Configuration": zero-area cells over coincident
//! copies of a vertex) carried from 2D corners to 3D ridges and corners, with the most normal
//! (Aubry & Löhner 2008, [`super::most_normal_3d`]) as the direction of every smooth patch.
//!
//! **Ridges.** An edge is a ridge when the surface turns by at least `fan_angle` across it: the
//! angle between its two faces' normals. It is convex when the fluid (the side the normals point
//! to, SPEC.md §2) sees it from outside the body: the far vertex of one face lies behind the
//! other's plane (exact `orient3d`). Only convex ridges separate; a concave ridge (the inner
//! corner of the U-shape) is marched over by one direction, as in 2D.
//!
//! **Sides.** Around a vertex, in counter-clockwise order seen from the fluid, its faces are cut
//! at its convex ridge edges. With two or more such edges, each arc of faces between two of them
//! is a *side*; with none or one (a ridge fading out there) the vertex has one side. A vertex is
//! smooth (one side, no convex ridge), a ridge end (one side, one convex ridge edge), a ridge
//! vertex (two sides) or a corner (three or more). A convex ridge meeting a concave one makes
//! two sides, not a corner. Each side gets one copy of the vertex, marching along the most normal
//! of that side's faces; a side whose faces do not fit an open hemisphere is refused with its
//! position.
//!
//! **Strips.** A ridge is a maximal chain of convex ridge edges through ridge vertices, ending at
//! corners or ridge ends, or closed. Between its two sides' copies every vertex of the ridge gets
//! k intermediate copies, slerped at fractions m/(k + 1), and k is *one number per ridge*: with Θ
//! the largest angle between the two sides' normals over the ridge's split vertices (its ridge
//! vertices and corners), k = ⌈Θ/`fan_step`⌉ − 1 (the 2D count). So neighbouring directions are
//! at most `fan_step` apart everywhere along it, closer where the ridge is gentler, and the strip
//! of virtual cells between consecutive copies runs unbroken from end to end. Across each ridge
//! edge (u, w) the copies of u and w pair up into k + 1 zero-area quads; where the ridge fades out
//! (w a ridge end, one copy) they close onto w's copy as triangles; an edge between two ridge ends
//! gets no cell (the single most normal of each end already sees both faces).
//!
//! **Fans.** At a corner with sides S_1 … S_m the copies of the sides and of its ridges' ends form
//! a polygon on the sphere of directions (counter-clockwise seen from outside). Its apex is the
//! most normal of the polygon's directions; the polygon is joined to the apex by R − 1 rings of
//! copies slerped towards it, R = ⌈(largest angle from the apex to the polygon)/`fan_step`⌉, and
//! triangulated band by band, each band's quads along their shorter diagonal. So the polygon's
//! and rings' edges and the spokes towards the apex are at most `fan_step` long; a band's
//! diagonal can be longer (47.6° in a cube's corner with 45° steps). A fan triangle that is not positive on the sphere (a polygon not
//! star-shaped around its apex, which a convex corner does not produce) fails the surface.
//!
//! The result is a closed, consistently oriented surface over the copies — real triangles on the
//! copies of their sides, the strips' quads and triangles, the fans' triangles — so that moving
//! every copy by h along its direction gives the offset front at height h, with no hole at the
//! ridges and corners.

use super::most_normal_3d::{face_unit_normals, most_normal, MostNormal};
use super::multiple_normals_2d::{virtual_segment_count, FanOptions};
use crate::error::StageError;
use crate::geometry::vec3::{self, P3};
use std::collections::HashMap;

/// What a wall vertex is, by its number of sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexKind {
    /// One side, no convex ridge edge.
    Smooth,
    /// One side and one convex ridge edge: a ridge fades out here.
    RidgeEnd,
    /// Two sides along a convex ridge.
    Ridge,
    /// Three or more sides.
    Corner,
}

/// Where a copy's direction comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CopyRole {
    /// The most normal of one side's faces.
    Side(usize),
    /// Between two sides along a ridge.
    Ridge(usize),
    /// Inside a corner's fan (a ring or the apex).
    Fan,
}

/// One marching direction of a wall vertex: one column of the layered mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalCopy {
    pub vertex: usize,
    /// Unit direction.
    pub normal: P3,
    pub role: CopyRole,
}

/// A group of a vertex's faces that one direction serves.
#[derive(Clone, Debug, PartialEq)]
pub struct Side {
    pub vertex: usize,
    /// Its faces, counter-clockwise around the vertex.
    pub faces: Vec<usize>,
    pub most_normal: MostNormal,
}

/// A ridge: a chain of convex ridge edges.
#[derive(Clone, Debug, PartialEq)]
pub struct Ridge {
    /// Its vertices in order (the first repeated at the end when closed).
    pub vertices: Vec<usize>,
    pub closed: bool,
    /// The largest angle between the two sides' normals over its split vertices, radians (0
    /// when none is split).
    pub largest_angle: f64,
    /// Intermediate copies per split vertex.
    pub intermediate: usize,
}

/// The virtual cells of one ridge edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Strip {
    pub ridge: usize,
    /// The edge (u, w) as the face on the chains' first side runs it.
    pub edge: [usize; 2],
    /// Copies of u from the side of the face holding u → w to the side of the face holding w → u;
    /// one copy when u is not split.
    pub chain_start: Vec<usize>,
    /// Copies of w, in the same order (same sides).
    pub chain_end: Vec<usize>,
    /// Zero-area cells over copies, oriented with the surface.
    pub cells: Vec<VirtualCell>,
}

/// A cell over copies: coincident at the wall, opening with height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VirtualCell {
    Quad([usize; 4]),
    Triangle([usize; 3]),
}

impl VirtualCell {
    pub fn copies(&self) -> &[usize] {
        match self {
            VirtualCell::Quad(q) => q,
            VirtualCell::Triangle(t) => t,
        }
    }
}

/// The fan of virtual triangles at one corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Fan {
    pub vertex: usize,
    /// The polygon of sides' and ridges' copies, counter-clockwise seen from outside the sphere.
    pub boundary: Vec<usize>,
    pub apex: usize,
    pub rings: usize,
    pub triangles: Vec<[usize; 3]>,
}

/// One edge where the surface turns by at least `fan_angle`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RidgeEdge {
    pub edge: [usize; 2],
    /// Angle between the two faces' normals, radians.
    pub turn: f64,
    pub convex: bool,
}

/// Every wall vertex's marching directions and the virtual cells between them.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceNormals {
    pub face_normals: Vec<P3>,
    pub vertex_kinds: Vec<VertexKind>,
    pub sides: Vec<Side>,
    /// Copies of vertex v: `copies[copy_offsets[v]..copy_offsets[v + 1]]`, its sides' first (in
    /// counter-clockwise order), then the ridges', then the fan's.
    pub copy_offsets: Vec<usize>,
    pub copies: Vec<NormalCopy>,
    /// The copy each corner of each wall triangle marches along.
    pub triangle_copies: Vec<[usize; 3]>,
    /// Convex and concave ridge edges, in edge order.
    pub ridge_edges: Vec<RidgeEdge>,
    pub ridges: Vec<Ridge>,
    pub strips: Vec<Strip>,
    pub fans: Vec<Fan>,
}

impl SurfaceNormals {
    /// The copies of vertex v.
    pub fn copies_of(&self, v: usize) -> &[NormalCopy] {
        &self.copies[self.copy_offsets[v]..self.copy_offsets[v + 1]]
    }
    /// The faces of the offset front over the copies: wall triangles, strip cells, fan
    /// triangles, each counter-clockwise seen from the fluid.
    pub fn front_faces(&self) -> impl Iterator<Item = &[usize]> + '_ {
        self.triangle_copies
            .iter()
            .map(|t| &t[..])
            .chain(self.strips.iter().flat_map(|s| s.cells.iter().map(|c| c.copies())))
            .chain(self.fans.iter().flat_map(|f| f.triangles.iter().map(|t| &t[..])))
    }
    /// The front's faces as triangles over copies, a strip quad (a, b, c, d) split into
    /// (a, b, c) and (a, c, d).
    pub fn front_triangles(&self) -> Vec<[usize; 3]> {
        let mut triangles = Vec::new();
        for face in self.front_faces() {
            for k in 1..face.len() - 1 {
                triangles.push([face[0], face[k], face[k + 1]]);
            }
        }
        triangles
    }
}

fn position(points: &[P3], v: usize) -> String {
    let p = points[v];
    format!("({:e}, {:e}, {:e})", p[0], p[1], p[2])
}

/// The triangle t rotated so that v comes first.
fn rotated_to(triangle: [usize; 3], v: usize) -> [usize; 3] {
    let k = triangle.iter().position(|&x| x == v).unwrap_or(0);
    [triangle[k], triangle[(k + 1) % 3], triangle[(k + 2) % 3]]
}

fn undirected(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

/// The sides, copies and virtual cells of a closed, consistently oriented surface whose normals
/// point into the fluid. See the module documentation.
pub fn surface_normals(points: &[P3], triangles: &[[usize; 3]], options: &FanOptions) -> Result<SurfaceNormals, StageError> {
    if !(options.fan_step > 0.0) || !(options.fan_angle >= 0.0) {
        return Err(StageError::bad_input("fan_step must be positive and fan_angle not negative"));
    }
    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&v| v >= points.len())) {
        return Err(StageError::bad_input(format!("a triangle {t:?} refers to a point that does not exist")));
    }
    let face_normals = face_unit_normals(points, triangles)?;
    let runs = directed_edges(points, triangles)?;
    let turns = edge_turns(points, triangles, &runs, &face_normals);
    let mut ridge_edges: Vec<RidgeEdge> = turns
        .iter()
        .filter(|(_, &(turn, _))| turn >= options.fan_angle)
        .map(|(&(u, w), &(turn, convex))| RidgeEdge { edge: [u, w], turn, convex })
        .collect();
    ridge_edges.sort_by_key(|r| r.edge);
    let around = faces_around(points, triangles, &runs)?;
    let is_convex_ridge = |a: usize, b: usize| {
        let (turn, convex) = turns[&undirected(a, b)];
        convex && turn >= options.fan_angle
    };
    let sides = VertexSides::new(points, triangles, &around, &face_normals, is_convex_ridge)?;
    let (mut ridges, ridge_of_edge) = trace_ridges(&sides.ridge_ends);
    count_intermediates(points, &sides, &mut ridges, &ridge_of_edge, options)?;
    let (copies, copy_offsets, chains, fans) = vertex_copies(points, &sides, &ridges, &ridge_of_edge, options)?;
    let triangle_copies: Vec<[usize; 3]> = (0..triangles.len())
        .map(|t| {
            std::array::from_fn(|k| {
                let v = triangles[t][k];
                copy_offsets[v] + sides.corner_side[t][k] - sides.offsets[v]
            })
        })
        .collect();
    let strips = ridge_strips(&ridge_edges, &sides.ridge_ends, &chains, &ridge_of_edge);
    let vertex_kinds = (0..points.len())
        .map(|v| match (sides.count(v), sides.ridge_ends[v].len()) {
            (0 | 1, 0) => VertexKind::Smooth,
            (0 | 1, _) => VertexKind::RidgeEnd,
            (2, _) => VertexKind::Ridge,
            _ => VertexKind::Corner,
        })
        .collect();
    Ok(SurfaceNormals {
        face_normals,
        vertex_kinds,
        sides: sides.sides,
        copy_offsets,
        copies,
        triangle_copies,
        ridge_edges,
        ridges,
        strips,
        fans,
    })
}

/// Directed edge → the triangle that runs it, refusing a surface that is open or inconsistently
/// oriented (in triangle order, so the message does not depend on hashing).
fn directed_edges(points: &[P3], triangles: &[[usize; 3]]) -> Result<HashMap<(usize, usize), usize>, StageError> {
    let mut runs: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            if runs.insert((tri[k], tri[(k + 1) % 3]), t).is_some() {
                return Err(StageError::bad_input(format!(
                    "two triangles run the edge at {} the same way: the surface is not consistently oriented",
                    position(points, tri[k])
                )));
            }
        }
    }
    for tri in triangles {
        for k in 0..3 {
            if !runs.contains_key(&(tri[(k + 1) % 3], tri[k])) {
                return Err(StageError::bad_input(format!("the surface is open at the edge at {}", position(points, tri[k]))));
            }
        }
    }
    Ok(runs)
}

/// Per undirected edge (u < w): the angle between its faces' normals and whether it is convex
/// (the far vertex of the face running w → u lies behind the plane of the face running u → w).
fn edge_turns(
    points: &[P3],
    triangles: &[[usize; 3]],
    runs: &HashMap<(usize, usize), usize>,
    face_normals: &[P3],
) -> HashMap<(usize, usize), (f64, bool)> {
    let mut turns = HashMap::with_capacity(runs.len() / 2);
    for (&(u, w), &t) in runs {
        if u < w {
            let t_back = runs[&(w, u)];
            let (near, far) = (rotated_to(triangles[t], u)[2], rotated_to(triangles[t_back], w)[2]);
            let convex = vec3::orient(points[u], points[w], points[near], points[far]) < 0.0;
            turns.insert((u, w), (vec3::angle(face_normals[t], face_normals[t_back]), convex));
        }
    }
    turns
}

/// The faces around every vertex, counter-clockwise seen from the fluid, from its lowest
/// triangle: after face (v, x, y) comes the face running v → y.
fn faces_around(points: &[P3], triangles: &[[usize; 3]], runs: &HashMap<(usize, usize), usize>) -> Result<Vec<Vec<usize>>, StageError> {
    let mut incident = vec![0usize; points.len()];
    let mut first_triangle = vec![usize::MAX; points.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            incident[v] += 1;
            first_triangle[v] = first_triangle[v].min(t);
        }
    }
    let mut around = vec![Vec::new(); points.len()];
    for v in (0..points.len()).filter(|&v| incident[v] > 0) {
        let start = first_triangle[v];
        let mut t = start;
        loop {
            around[v].push(t);
            t = runs[&(v, rotated_to(triangles[t], v)[2])];
            if t == start || around[v].len() > incident[v] {
                break;
            }
        }
        if around[v].len() != incident[v] {
            return Err(StageError::bad_input(format!(
                "non-manifold vertex at {}: its faces form more than one fan",
                position(points, v)
            )));
        }
    }
    Ok(around)
}

/// The sides of every vertex (module documentation, "Sides").
struct VertexSides {
    sides: Vec<Side>,
    /// Sides of vertex v: `sides[offsets[v]..offsets[v + 1]]`, counter-clockwise.
    offsets: Vec<usize>,
    /// Per vertex, the other ends of its convex ridge edges, counter-clockwise; side j of a split
    /// vertex follows its convex ridge edge j.
    ridge_ends: Vec<Vec<usize>>,
    /// The side of each corner of each triangle.
    corner_side: Vec<[usize; 3]>,
}

impl VertexSides {
    fn new(
        points: &[P3],
        triangles: &[[usize; 3]],
        around: &[Vec<usize>],
        face_normals: &[P3],
        is_convex_ridge: impl Fn(usize, usize) -> bool,
    ) -> Result<VertexSides, StageError> {
        let mut sides: Vec<Side> = Vec::new();
        let mut offsets = vec![0usize; points.len() + 1];
        let mut ridge_ends: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
        let mut corner_side = vec![[usize::MAX; 3]; triangles.len()];
        for v in 0..points.len() {
            offsets[v] = sides.len();
            let faces = &around[v];
            // Edge i of the fan, (v, ends[i]), lies between faces i and i + 1.
            let ends: Vec<usize> = faces.iter().map(|&t| rotated_to(triangles[t], v)[2]).collect();
            let cuts: Vec<usize> = (0..faces.len()).filter(|&i| is_convex_ridge(v, ends[i])).collect();
            ridge_ends[v] = cuts.iter().map(|&i| ends[i]).collect();
            let groups: Vec<Vec<usize>> = if faces.is_empty() {
                Vec::new()
            } else if cuts.len() < 2 {
                vec![faces.clone()]
            } else {
                (0..cuts.len())
                    .map(|j| {
                        let (from, to) = (cuts[j] + 1, cuts[(j + 1) % cuts.len()]);
                        let count = (to + faces.len() - from) % faces.len() + 1;
                        (0..count).map(|i| faces[(from + i) % faces.len()]).collect()
                    })
                    .collect()
            };
            for group in groups {
                let normals: Vec<P3> = group.iter().map(|&t| face_normals[t]).collect();
                let most_normal = most_normal(&normals)
                    .map_err(|e| StageError::bad_input(format!("wall vertex at {}: {e}", position(points, v))))?;
                for &t in &group {
                    let k = triangles[t].iter().position(|&x| x == v).unwrap_or(0);
                    corner_side[t][k] = sides.len();
                }
                sides.push(Side { vertex: v, faces: group, most_normal });
            }
        }
        offsets[points.len()] = sides.len();
        Ok(VertexSides { sides, offsets, ridge_ends, corner_side })
    }

    fn count(&self, v: usize) -> usize {
        self.offsets[v + 1] - self.offsets[v]
    }

    fn is_split(&self, v: usize) -> bool {
        self.count(v) >= 2
    }

    /// The sides after and before convex ridge edge j of a split vertex: its sides j and j − 1.
    fn around_edge(&self, v: usize, j: usize) -> (usize, usize) {
        let m = self.count(v);
        (self.offsets[v] + j, self.offsets[v] + (j + m - 1) % m)
    }
}

/// The ridges: chains of convex ridge edges through vertices with exactly two of them, from the
/// other vertices first, then the closed ones. Also the ridge of every convex ridge edge.
fn trace_ridges(ridge_ends: &[Vec<usize>]) -> (Vec<Ridge>, HashMap<(usize, usize), usize>) {
    let mut ridges: Vec<Ridge> = Vec::new();
    let mut ridge_of_edge: HashMap<(usize, usize), usize> = HashMap::new();
    let degree = |v: usize| ridge_ends[v].len();
    let vertices = 0..ridge_ends.len();
    let mut starts: Vec<usize> = vertices.clone().filter(|&v| degree(v) > 0 && degree(v) != 2).collect();
    starts.extend(vertices.filter(|&v| degree(v) == 2));
    for &start in &starts {
        for &first in &ridge_ends[start] {
            if ridge_of_edge.contains_key(&undirected(start, first)) {
                continue;
            }
            let id = ridges.len();
            let mut chain = vec![start];
            let (mut previous, mut at) = (start, first);
            loop {
                ridge_of_edge.insert(undirected(previous, at), id);
                chain.push(at);
                if at == start || degree(at) != 2 {
                    break;
                }
                let next = ridge_ends[at].iter().copied().find(|&x| x != previous).unwrap_or(previous);
                if ridge_of_edge.contains_key(&undirected(at, next)) {
                    break;
                }
                (previous, at) = (at, next);
            }
            let closed = chain.len() > 2 && chain.first() == chain.last();
            ridges.push(Ridge { vertices: chain, closed, largest_angle: 0.0, intermediate: 0 });
        }
    }
    (ridges, ridge_of_edge)
}

/// One intermediate count per ridge, from its largest side-to-side angle (the 2D count).
fn count_intermediates(
    points: &[P3],
    sides: &VertexSides,
    ridges: &mut [Ridge],
    ridge_of_edge: &HashMap<(usize, usize), usize>,
    options: &FanOptions,
) -> Result<(), StageError> {
    for v in (0..points.len()).filter(|&v| sides.is_split(v)) {
        for (j, &w) in sides.ridge_ends[v].iter().enumerate() {
            let (after, before) = sides.around_edge(v, j);
            let theta = vec3::angle(sides.sides[after].most_normal.normal, sides.sides[before].most_normal.normal);
            if theta > std::f64::consts::PI * (1.0 - 1e-9) {
                return Err(StageError::bad_input(format!(
                    "the surface folds back onto itself at the ridge through {}",
                    position(points, v)
                )));
            }
            let ridge = &mut ridges[ridge_of_edge[&undirected(v, w)]];
            ridge.largest_angle = ridge.largest_angle.max(theta);
        }
    }
    let count_options = FanOptions { fan_angle: 0.0, ..*options };
    for ridge in ridges {
        ridge.intermediate = if ridge.largest_angle > 0.0 { virtual_segment_count(ridge.largest_angle, &count_options) } else { 0 };
    }
    Ok(())
}

/// Copies per vertex and chains per (vertex, convex ridge edge).
type Copies = (Vec<NormalCopy>, Vec<usize>, Vec<Vec<Vec<usize>>>, Vec<Fan>);

/// Every vertex's copies: its sides' first, then the ridges' intermediates, then its fan's. Chain
/// j of a vertex runs along its convex ridge edge j from the side after that edge to the side
/// before it (one copy for a vertex that is not split).
fn vertex_copies(
    points: &[P3],
    sides: &VertexSides,
    ridges: &[Ridge],
    ridge_of_edge: &HashMap<(usize, usize), usize>,
    options: &FanOptions,
) -> Result<Copies, StageError> {
    let mut copies: Vec<NormalCopy> = Vec::new();
    let mut offsets = vec![0usize; points.len() + 1];
    let mut chains: Vec<Vec<Vec<usize>>> = vec![Vec::new(); points.len()];
    let mut fans: Vec<Fan> = Vec::new();
    for v in 0..points.len() {
        offsets[v] = copies.len();
        let first_side = sides.offsets[v];
        for (s, side) in sides.sides.iter().enumerate().take(sides.offsets[v + 1]).skip(first_side) {
            copies.push(NormalCopy { vertex: v, normal: side.most_normal.normal, role: CopyRole::Side(s) });
        }
        let ends = &sides.ridge_ends[v];
        if !sides.is_split(v) {
            chains[v] = vec![vec![offsets[v]]; ends.len()];
            continue;
        }
        let copy_of_side = |s: usize| offsets[v] + s - first_side;
        let mut vertex_chains: Vec<Vec<usize>> = Vec::with_capacity(ends.len());
        for (j, &w) in ends.iter().enumerate() {
            if sides.count(v) == 2 && j == 1 {
                // Both ridge edges of a ridge vertex share one chain, walked the other way.
                let reversed = vertex_chains[0].iter().rev().copied().collect();
                vertex_chains.push(reversed);
                continue;
            }
            let ridge = ridge_of_edge[&undirected(v, w)];
            let (after, before) = sides.around_edge(v, j);
            let k = ridges[ridge].intermediate;
            let (a, b) = (sides.sides[after].most_normal.normal, sides.sides[before].most_normal.normal);
            let mut chain = vec![copy_of_side(after)];
            for m in 1..=k {
                chain.push(copies.len());
                let normal = vec3::slerp(a, b, m as f64 / (k + 1) as f64);
                copies.push(NormalCopy { vertex: v, normal, role: CopyRole::Ridge(ridge) });
            }
            chain.push(copy_of_side(before));
            vertex_chains.push(chain);
        }
        if sides.count(v) >= 3 {
            let fan = corner_fan(v, &vertex_chains, &mut copies, options)
                .map_err(|e| StageError::failed(format!("corner at {}: {e}", position(points, v))))?;
            fans.push(fan);
        }
        chains[v] = vertex_chains;
    }
    offsets[points.len()] = copies.len();
    Ok((copies, offsets, chains, fans))
}

/// The strips of the convex ridge edges, each (u, w) with u < w as the face on its chains' first
/// side runs it (module documentation, "Strips").
fn ridge_strips(
    ridge_edges: &[RidgeEdge],
    ridge_ends: &[Vec<usize>],
    chains: &[Vec<Vec<usize>>],
    ridge_of_edge: &HashMap<(usize, usize), usize>,
) -> Vec<Strip> {
    let chain_along = |v: usize, other: usize| {
        let j = ridge_ends[v].iter().position(|&x| x == other).unwrap_or(0);
        &chains[v][j]
    };
    let mut strips = Vec::new();
    for r in ridge_edges.iter().filter(|r| r.convex) {
        let [u, w] = r.edge;
        let chain_start = chain_along(u, w).clone();
        // w's chain runs from the side of the face holding w → u: reversed, it matches u's.
        let chain_end: Vec<usize> = chain_along(w, u).iter().rev().copied().collect();
        let (c, d) = (&chain_start, &chain_end);
        let cells: Vec<VirtualCell> = match (c.len() - 1, d.len() - 1) {
            (0, 0) => Vec::new(),
            (kc, 0) => (0..kc).map(|i| VirtualCell::Triangle([c[i], c[i + 1], d[0]])).collect(),
            (0, kd) => (0..kd).map(|i| VirtualCell::Triangle([c[0], d[i + 1], d[i]])).collect(),
            (kc, kd) if kc == kd => (0..kc).map(|i| VirtualCell::Quad([c[i], c[i + 1], d[i + 1], d[i]])).collect(),
            _ => unreachable!("one intermediate count per ridge"),
        };
        strips.push(Strip { ridge: ridge_of_edge[&(u, w)], edge: [u, w], chain_start, chain_end, cells });
    }
    strips
}

/// The fan of a corner whose chains (one per convex ridge edge, counter-clockwise) are given:
/// appends its ring and apex copies and returns its triangles.
fn corner_fan(v: usize, chains: &[Vec<usize>], copies: &mut Vec<NormalCopy>, options: &FanOptions) -> Result<Fan, String> {
    let m = chains.len();
    // Side j follows edge j and precedes edge j + 1, whose chain runs from side j + 1 back to j.
    let mut boundary = Vec::new();
    for j in 0..m {
        let next = &chains[(j + 1) % m];
        boundary.push(chains[j][0]);
        boundary.extend(next[1..next.len() - 1].iter().rev());
    }
    let directions: Vec<P3> = boundary.iter().map(|&c| copies[c].normal).collect();
    let apex_direction = most_normal(&directions).map_err(|e| format!("its sides' directions have no common apex: {e}"))?;
    let apex_normal = apex_direction.normal;
    let widest = directions.iter().map(|&d| vec3::angle(d, apex_normal)).fold(0.0, f64::max);
    let rings = ((widest / options.fan_step * (1.0 - 1e-12)).ceil() as usize).max(1);
    // Ring r (0 = the boundary) at fraction r / rings from the boundary to the apex.
    let mut ring_copies: Vec<Vec<usize>> = vec![boundary.clone()];
    for r in 1..rings {
        let ring = directions
            .iter()
            .map(|&d| {
                copies.push(NormalCopy { vertex: v, normal: vec3::slerp(d, apex_normal, r as f64 / rings as f64), role: CopyRole::Fan });
                copies.len() - 1
            })
            .collect();
        ring_copies.push(ring);
    }
    let apex = copies.len();
    copies.push(NormalCopy { vertex: v, normal: apex_normal, role: CopyRole::Fan });
    let n = boundary.len();
    let mut triangles = Vec::with_capacity(n * (2 * rings - 1));
    for r in 0..rings {
        let outer = &ring_copies[r];
        for j in 0..n {
            let (a, b) = (outer[j], outer[(j + 1) % n]);
            if r + 1 < rings {
                // The band's quad (a, b, b', a') split along its shorter diagonal.
                let inner = &ring_copies[r + 1];
                let (inner_a, inner_b) = (inner[j], inner[(j + 1) % n]);
                let angle = |x: usize, y: usize| vec3::angle(copies[x].normal, copies[y].normal);
                if angle(a, inner_b) <= angle(b, inner_a) {
                    triangles.push([a, b, inner_b]);
                    triangles.push([a, inner_b, inner_a]);
                } else {
                    triangles.push([a, b, inner_a]);
                    triangles.push([b, inner_b, inner_a]);
                }
            } else {
                triangles.push([apex, a, b]);
            }
        }
    }
    for t in &triangles {
        let [a, b, c] = t.map(|i| copies[i].normal);
        if !(vec3::dot(a, vec3::cross(b, c)) > 0.0) {
            return Err("its directions do not make a fan around one apex (the corner is not convex)".into());
        }
    }
    Ok(Fan { vertex: v, boundary, apex, rings, triangles })
}
