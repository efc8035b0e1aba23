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
use crate::error::FrontError;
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
pub fn surface_normals(points: &[P3], triangles: &[[usize; 3]], options: &FanOptions) -> Result<SurfaceNormals, FrontError> {
    if !(options.fan_step > 0.0) || !(options.fan_angle >= 0.0) {
        return Err(FrontError::new("fan_step must be positive and fan_angle not negative"));
    }
    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&v| v >= points.len())) {
        return Err(FrontError::new(format!("a triangle {t:?} refers to a point that does not exist")));
    }
    let face_normals = face_unit_normals(points, triangles)?;

    // Directed edge → the triangle that runs it.
    let mut runs: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            if runs.insert((tri[k], tri[(k + 1) % 3]), t).is_some() {
                return Err(FrontError::new(format!(
                    "two triangles run the edge at {} the same way: the surface is not consistently oriented",
                    position(points, tri[k])
                )));
            }
        }
    }

    // Turning angle and convexity of every edge.
    let mut edge_turn: HashMap<(usize, usize), (f64, bool)> = HashMap::with_capacity(runs.len() / 2);
    for (&(u, w), &t) in &runs {
        if u > w {
            continue;
        }
        let Some(&t_back) = runs.get(&(w, u)) else {
            return Err(FrontError::new(format!("the surface is open at the edge at {}", position(points, u))));
        };
        let far = rotated_to(triangles[t_back], w)[2];
        let convex = vec3::orient(points[u], points[w], points[rotated_to(triangles[t], u)[2]], points[far]) < 0.0;
        edge_turn.insert((u, w), (vec3::angle(face_normals[t], face_normals[t_back]), convex));
    }
    let is_convex_ridge = |a: usize, b: usize| {
        let (turn, convex) = edge_turn[&undirected(a, b)];
        convex && turn >= options.fan_angle
    };
    let mut ridge_edges: Vec<RidgeEdge> = edge_turn
        .iter()
        .filter(|(_, &(turn, _))| turn >= options.fan_angle)
        .map(|(&(u, w), &(turn, convex))| RidgeEdge { edge: [u, w], turn, convex })
        .collect();
    ridge_edges.sort_by_key(|r| r.edge);

    // Faces around every vertex, counter-clockwise from the fluid, from its lowest triangle.
    let mut first_triangle = vec![usize::MAX; points.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            first_triangle[v] = first_triangle[v].min(t);
        }
    }
    let mut fans_of_faces: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    for v in 0..points.len() {
        if first_triangle[v] == usize::MAX {
            continue;
        }
        let start = first_triangle[v];
        let mut t = start;
        loop {
            fans_of_faces[v].push(t);
            let [_, _, y] = rotated_to(triangles[t], v);
            t = runs[&(v, y)];
            if t == start {
                break;
            }
            if fans_of_faces[v].len() > triangles.len() {
                return Err(FrontError::new(format!("the faces around {} do not close", position(points, v))));
            }
        }
    }

    // Sides. Edge i of vertex v's fan is (v, y_i) between faces i and i + 1.
    let mut sides: Vec<Side> = Vec::new();
    let mut side_offsets = vec![0usize; points.len() + 1];
    // For each vertex, its convex ridge edges' other ends in counter-clockwise order, with the
    // side after each.
    let mut vertex_ridge_edges: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    let mut corner_side = vec![[usize::MAX; 3]; triangles.len()];
    for v in 0..points.len() {
        side_offsets[v] = sides.len();
        let faces = &fans_of_faces[v];
        if faces.is_empty() {
            continue;
        }
        let ends: Vec<usize> = faces.iter().map(|&t| rotated_to(triangles[t], v)[2]).collect();
        let cuts: Vec<usize> = (0..faces.len()).filter(|&i| is_convex_ridge(v, ends[i])).collect();
        vertex_ridge_edges[v] = cuts.iter().map(|&i| ends[i]).collect();
        let groups: Vec<Vec<usize>> = if cuts.len() < 2 {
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
            let most_normal = most_normal(&normals).map_err(|e| {
                FrontError::new(format!("wall vertex at {}: {e}", position(points, v)))
            })?;
            for &t in &group {
                let k = triangles[t].iter().position(|&x| x == v).unwrap_or(0);
                corner_side[t][k] = sides.len();
            }
            sides.push(Side { vertex: v, faces: group, most_normal });
        }
    }
    side_offsets[points.len()] = sides.len();
    let side_count = |v: usize| side_offsets[v + 1] - side_offsets[v];
    let vertex_kinds: Vec<VertexKind> = (0..points.len())
        .map(|v| match (side_count(v), vertex_ridge_edges[v].len()) {
            (0 | 1, 0) => VertexKind::Smooth,
            (0 | 1, _) => VertexKind::RidgeEnd,
            (2, _) => VertexKind::Ridge,
            _ => VertexKind::Corner,
        })
        .collect();
    // The sides after and before convex ridge edge j of vertex v: sides j and j − 1.
    let sides_at = |v: usize, j: usize| {
        let m = side_count(v);
        (side_offsets[v] + j, side_offsets[v] + (j + m - 1) % m)
    };
    let split = |v: usize| side_count(v) >= 2;

    // Ridges: chains through vertices with exactly two convex ridge edges.
    let mut ridges: Vec<Ridge> = Vec::new();
    let mut ridge_of_edge: HashMap<(usize, usize), usize> = HashMap::new();
    let degree = |v: usize| vertex_ridge_edges[v].len();
    let mut starts: Vec<usize> = (0..points.len()).filter(|&v| degree(v) > 0 && degree(v) != 2).collect();
    starts.extend((0..points.len()).filter(|&v| degree(v) == 2));
    for &start in &starts {
        for &first in &vertex_ridge_edges[start] {
            if ridge_of_edge.contains_key(&undirected(start, first)) {
                continue;
            }
            let id = ridges.len();
            let mut vertices = vec![start];
            let (mut previous, mut at) = (start, first);
            loop {
                ridge_of_edge.insert(undirected(previous, at), id);
                vertices.push(at);
                if at == start || degree(at) != 2 {
                    break;
                }
                let next = vertex_ridge_edges[at].iter().copied().find(|&x| x != previous).unwrap_or(previous);
                if ridge_of_edge.contains_key(&undirected(at, next)) {
                    break;
                }
                (previous, at) = (at, next);
            }
            let closed = vertices.len() > 2 && vertices.first() == vertices.last();
            ridges.push(Ridge { vertices, closed, largest_angle: 0.0, intermediate: 0 });
        }
    }
    // One count per ridge, from its largest side-to-side angle.
    let count_options = FanOptions { fan_angle: 0.0, ..*options };
    for v in 0..points.len() {
        if !split(v) {
            continue;
        }
        for (j, &w) in vertex_ridge_edges[v].iter().enumerate() {
            let (after, before) = sides_at(v, j);
            let theta = vec3::angle(sides[after].most_normal.normal, sides[before].most_normal.normal);
            if theta > std::f64::consts::PI * (1.0 - 1e-9) {
                return Err(FrontError::new(format!(
                    "the surface folds back onto itself at the ridge through {}",
                    position(points, v)
                )));
            }
            let ridge = &mut ridges[ridge_of_edge[&undirected(v, w)]];
            ridge.largest_angle = ridge.largest_angle.max(theta);
        }
    }
    for ridge in &mut ridges {
        ridge.intermediate = if ridge.largest_angle > 0.0 { virtual_segment_count(ridge.largest_angle, &count_options) } else { 0 };
    }

    // Copies: sides first, then the ridges' intermediates, then the fan's. Chain j of a vertex
    // runs along its convex ridge edge j from the side after that edge to the side before it.
    let mut copies: Vec<NormalCopy> = Vec::new();
    let mut copy_offsets = vec![0usize; points.len() + 1];
    let mut chains: Vec<Vec<Vec<usize>>> = vec![Vec::new(); points.len()];
    let mut fans: Vec<Fan> = Vec::new();
    for v in 0..points.len() {
        copy_offsets[v] = copies.len();
        let first_side = side_offsets[v];
        for (s, side) in sides.iter().enumerate().take(side_offsets[v + 1]).skip(first_side) {
            copies.push(NormalCopy { vertex: v, normal: side.most_normal.normal, role: CopyRole::Side(s) });
        }
        if !split(v) {
            chains[v] = vec![vec![copy_offsets[v]]; degree(v)];
            continue;
        }
        let copy_of_side = |s: usize| copy_offsets[v] + s - first_side;
        let mut vertex_chains: Vec<Vec<usize>> = Vec::with_capacity(degree(v));
        for (j, &w) in vertex_ridge_edges[v].iter().enumerate() {
            if side_count(v) == 2 && j == 1 {
                // Both ridge edges of a ridge vertex share one chain, walked the other way.
                let reversed = vertex_chains[0].iter().rev().copied().collect();
                vertex_chains.push(reversed);
                continue;
            }
            let ridge_id = ridge_of_edge[&undirected(v, w)];
            let (after, before) = sides_at(v, j);
            let k = ridges[ridge_id].intermediate;
            let (a, b) = (sides[after].most_normal.normal, sides[before].most_normal.normal);
            let mut chain = vec![copy_of_side(after)];
            for m in 1..=k {
                chain.push(copies.len());
                let normal = vec3::slerp(a, b, m as f64 / (k + 1) as f64);
                copies.push(NormalCopy { vertex: v, normal, role: CopyRole::Ridge(ridge_id) });
            }
            chain.push(copy_of_side(before));
            vertex_chains.push(chain);
        }
        if side_count(v) >= 3 {
            fans.push(corner_fan(v, &vertex_chains, &mut copies, options).map_err(|e| {
                FrontError::failed(format!("corner at {}: {e}", position(points, v)))
            })?);
        }
        chains[v] = vertex_chains;
    }
    copy_offsets[points.len()] = copies.len();

    let triangle_copies: Vec<[usize; 3]> = (0..triangles.len())
        .map(|t| std::array::from_fn(|k| {
            let v = triangles[t][k];
            copy_offsets[v] + corner_side[t][k] - side_offsets[v]
        }))
        .collect();

    // Strips over the convex ridge edges, each (u, w) with u < w as runs[(u, w)] runs it.
    let chain_along = |v: usize, other: usize| {
        let j = vertex_ridge_edges[v].iter().position(|&x| x == other).unwrap_or(0);
        &chains[v][j]
    };
    let mut strips = Vec::new();
    for r in ridge_edges.iter().filter(|r| r.convex) {
        let [u, w] = r.edge;
        let chain_start = chain_along(u, w).clone();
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

    Ok(SurfaceNormals {
        face_normals,
        vertex_kinds,
        sides,
        copy_offsets,
        copies,
        triangle_copies,
        ridge_edges,
        ridges,
        strips,
        fans,
    })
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
