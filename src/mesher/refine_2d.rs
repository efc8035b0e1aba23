//! Delaunay refinement of the region enclosed by closed boundary loops whose edges must never be
//! split (a split front edge would leave a hanging node on a quad).
//!
//! The scheme is Ruppert's (J. Algorithms 18, 1995; Shewchuk, "Delaunay refinement algorithms for
//! triangular mesh generation", CGTA 22, 2002) with Üngör's off-centres (LATIN 2004) as the
//! inserted points: repeatedly insert a point for a triangle whose smallest angle is below the
//! target or whose circumradius exceeds the local size. Where Ruppert would split a boundary edge
//! this never does. Instead every boundary edge owns a protection disk — the circumcircle of the
//! equilateral triangle standing on it inside the domain (larger than Ruppert's diametral circle on
//! that side). A candidate hidden behind an edge or inside its disk is replaced by that edge's apex
//! (its ideal partner) if the apex is in the domain, outside every disk and clear of existing
//! vertices; otherwise the candidate itself is kept only if every edge whose disk it enters still
//! makes a triangle with it whose smallest angle is at least the accepted angle; otherwise the
//! triangle is given up and counted. Input angles below the exemption keep whatever angle they
//! have (as in Ruppert's treatment of small input angles). The number of inserted vertices is
//! bounded by an explicit budget, and whether refinement finished within it is reported.
//!
//! Boundary edges must be oriented with the domain on their left (SPEC.md §2).

use crate::mesher::cdt_2d::{self, Cdt, CdtError};
use crate::mesher::size_field_2d::SizeField;
use spade::handles::FixedVertexHandle;
use spade::{Point2, PositionInTriangulation, Triangulation};
use crate::geometry::segment::plain_distance;
use crate::geometry::spatial_index::{BoxTree, Bounds};
use std::collections::{HashMap, HashSet};

/// A triangle is too large when its circumradius exceeds this multiple of the local size
/// (an equilateral triangle of edge h has circumradius h/√3 ≈ 0.577 h).
const SIZE_RATIO: f64 = 0.75;

/// How far above the target angle off-centres aim, degrees.
const OFF_CENTRE_MARGIN_DEG: f64 = 1.0;

pub struct RefineInput<'a> {
    /// Boundary points: the triangulation's first vertices, in this order.
    pub points: &'a [[f64; 2]],
    /// Boundary edges (closed loops, domain on the left), never split.
    pub edges: &'a [[usize; 2]],
    pub sizes: &'a SizeField,
    /// Per boundary point: its angles are exempt from the angle target.
    pub exempt: &'a [bool],
    /// Refinement target for the smallest angle, degrees.
    pub target_angle_deg: f64,
    /// Smallest angle a point may give a boundary edge when it enters the edge's protection disk.
    pub accept_angle_deg: f64,
    /// At most this many vertices are added.
    pub max_steiner: usize,
}

pub struct Refined {
    /// Added vertices; triangle index `points.len() + k` is `steiner[k]`.
    pub steiner: Vec<[f64; 2]>,
    /// Domain triangles, counter-clockwise.
    pub triangles: Vec<[usize; 3]>,
    /// True when refinement stopped because no treatable triangle was left, false when the
    /// vertex budget ran out first.
    pub complete: bool,
    /// Triangles still below the targets that could not be treated without splitting the boundary.
    pub given_up: usize,
    pub rounds: usize,
}

pub fn refine(input: &RefineInput) -> Result<Refined, CdtError> {
    let mut cdt = cdt_2d::triangulate(input.points, input.edges)?;
    let domain = EvenOdd::new(input.points, input.edges);
    let guard = ProtectionDisks::new(input.points, input.edges);
    let oriented: HashMap<(usize, usize), [usize; 2]> =
        input.edges.iter().map(|e| ((e[0].min(e[1]), e[0].max(e[1])), *e)).collect();
    let mut size: Vec<f64> = input.points.iter().map(|&p| input.sizes.at(p)).collect();
    let mut exempt = input.exempt.to_vec();
    exempt.resize(input.points.len(), false);
    let mut given_up: HashSet<[usize; 3]> = HashSet::new();
    let mut steiner = 0usize;
    let mut rounds = 0usize;
    let complete = loop {
        rounds += 1;
        let bad = bad_triangles(&cdt, &size, &exempt, input.target_angle_deg, &given_up)?;
        if bad.is_empty() {
            break true;
        }
        if steiner >= input.max_steiner {
            break false;
        }
        let mut inserted = 0;
        for (_, tri) in bad {
            if steiner >= input.max_steiner {
                break;
            }
            if !face_exists(&cdt, tri) {
                continue;
            }
            let refiner = Refiner { size: &size, target_angle_deg: input.target_angle_deg, accept_angle_deg: input.accept_angle_deg, cdt: &cdt, domain: &domain, guard: &guard, oriented: &oriented };
            match refiner.choose_point(tri, steiner) {
                Some(p) => {
                    let handle = cdt.insert(Point2::new(p[0], p[1])).map_err(|_| CdtError::BadCoordinate { point: 0 })?;
                    if handle.index() != size.len() {
                        // Landed on an existing vertex: nothing was added.
                        given_up.insert(sorted(tri));
                        continue;
                    }
                    size.push(input.sizes.at(p));
                    exempt.push(false);
                    steiner += 1;
                    inserted += 1;
                }
                None => {
                    given_up.insert(sorted(tri));
                }
            }
        }
        if inserted == 0 {
            break true;
        }
    };
    let remaining = bad_triangles(&cdt, &size, &exempt, input.target_angle_deg, &HashSet::new())?;
    let triangles = cdt_2d::odd_faces(&cdt)?;
    let steiner_points = cdt.vertices().skip(input.points.len()).map(|v| [v.position().x, v.position().y]).collect();
    Ok(Refined { steiner: steiner_points, triangles, complete, given_up: remaining.len(), rounds })
}

fn sorted(mut t: [usize; 3]) -> [usize; 3] {
    t.sort_unstable();
    t
}

/// Order keys are compared after rounding to this (degrees, or a ratio of sizes).
const QUANTUM: f64 = 1e-9;

fn quantized(key: f64) -> i64 {
    (key / QUANTUM).round() as i64
}

/// The triangle's vertices in the same cyclic order, starting from the smallest number.
fn canonical_rotation(t: [usize; 3]) -> [usize; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

fn face_exists(cdt: &Cdt, t: [usize; 3]) -> bool {
    let (a, b) = (FixedVertexHandle::from_index(t[0]), FixedVertexHandle::from_index(t[1]));
    cdt.get_edge_from_neighbors(a, b)
        .and_then(|e| e.opposite_vertex())
        .is_some_and(|v| v.fix().index() == t[2])
}

/// Domain triangles below the angle target (ignoring exempt corners) or above the size, worst
/// first: angle violations by increasing angle, then size violations by decreasing ratio.
fn bad_triangles(
    cdt: &Cdt,
    size: &[f64],
    exempt: &[bool],
    target_angle_deg: f64,
    skip: &HashSet<[usize; 3]>,
) -> Result<Vec<(f64, [usize; 3])>, CdtError> {
    let parity = cdt_2d::face_parity(cdt)?;
    let mut bad = Vec::new();
    for face in cdt.inner_faces() {
        if !parity[face.fix().index()] {
            continue;
        }
        let v = face.vertices();
        let ids = v.map(|h| h.fix().index());
        let p = v.map(|h| [h.position().x, h.position().y]);
        let angles = cdt_2d::angles_deg(p[0], p[1], p[2]);
        let min_angle = (0..3).filter(|&k| !exempt[ids[k]]).map(|k| angles[k]).fold(180.0, f64::min);
        let (_, r2) = face.circumcircle();
        let local = ids.iter().map(|&i| size[i]).fold(f64::INFINITY, f64::min);
        let ratio = r2.sqrt() / (SIZE_RATIO * local);
        let key = if min_angle < target_angle_deg - 1e-9 {
            min_angle - 1000.0
        } else if ratio > 1.0 {
            -ratio
        } else {
            continue;
        };
        if !skip.contains(&sorted(ids)) {
            bad.push((key, canonical_rotation(ids)));
        }
    }
    // Keys equal in exact arithmetic (cocircular neighbours, mirror images) come out equal or an
    // ulp apart: rounded to QUANTUM and tied by vertex numbers, the order does not depend on the
    // rounding of the input (the same mesh after a scaling), nor on spade's face numbering.
    bad.sort_by_key(|&(key, ids)| (quantized(key), sorted(ids)));
    Ok(bad)
}

struct Refiner<'a> {
    /// Size wanted at each vertex.
    size: &'a [f64],
    target_angle_deg: f64,
    accept_angle_deg: f64,
    cdt: &'a Cdt,
    domain: &'a EvenOdd,
    guard: &'a ProtectionDisks,
    oriented: &'a HashMap<(usize, usize), [usize; 2]>,
}

impl Refiner<'_> {
    /// The point to insert for a bad triangle, or None when it must be given up: the candidate,
    /// moved clear of the triangulation's edges near it.
    /// `serial` (the number of points inserted before) seeds the point's jitter.
    fn choose_point(&self, tri: [usize; 3], serial: usize) -> Option<[f64; 2]> {
        let p = tri.map(|i| self.position(i));
        let centroid = [(p[0][0] + p[1][0] + p[2][0]) / 3.0, (p[0][1] + p[1][1] + p[2][1]) / 3.0];
        let shortest = (0..3).map(|k| plain_distance(p[k], p[(k + 1) % 3])).fold(f64::INFINITY, f64::min);
        let c = jittered(self.candidate(tri)?, JITTER * shortest, serial);
        let c = self.clear_of_edges(c, centroid);
        (self.domain.contains(c) && self.insertable(c, 0.0)).then_some(c)
    }

    /// `c`, or where it lies on an edge of the triangulation up to rounding (the circumcentre of
    /// a right triangle is the midpoint of its hypotenuse; mirror-image points line up), the point
    /// [`EDGE_CLEARANCE`] × the edge's length from it on the side of `towards` (the domain's side
    /// of a boundary edge): which triangle it lands in, and whether on a constraint or beside it,
    /// would otherwise follow the rounding of the input, and so would the rest of the refinement.
    fn clear_of_edges(&self, mut c: [f64; 2], towards: [f64; 2]) -> [f64; 2] {
        for _ in 0..3 {
            let sides: Vec<[usize; 2]> = match self.cdt.locate(Point2::new(c[0], c[1])) {
                PositionInTriangulation::OnFace(face) => {
                    let v = self.cdt.face(face).vertices().map(|v| v.fix().index());
                    vec![[v[0], v[1]], [v[1], v[2]], [v[2], v[0]]]
                }
                PositionInTriangulation::OnEdge(edge) => {
                    vec![self.cdt.directed_edge(edge).vertices().map(|v| v.fix().index())]
                }
                _ => return c,
            };
            let mut moved = false;
            for [i, j] in sides {
                let (a, b) = (self.position(i), self.position(j));
                // a boundary edge: a point just on the domain's side of it (its left)
                let towards = match self.oriented.get(&(i.min(j), i.max(j))) {
                    Some(e) => {
                        let (a, b) = (self.position(e[0]), self.position(e[1]));
                        [0.5 * (a[0] + b[0]) - (b[1] - a[1]), 0.5 * (a[1] + b[1]) + (b[0] - a[0])]
                    }
                    None => towards,
                };
                if let Some(cleared) = clear_of_segment(a, b, c, towards) {
                    c = cleared;
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
        c
    }

    /// The point the refinement would insert for a bad triangle, or None when it must be given up.
    fn candidate(&self, tri: [usize; 3]) -> Option<[f64; 2]> {
        let p = tri.map(|i| self.position(i));
        let centroid = [(p[0][0] + p[1][0] + p[2][0]) / 3.0, (p[0][1] + p[1][1] + p[2][1]) / 3.0];
        // The off-centre aims a little above the target: a triangle made exactly at the target
        // would read as bad again after rounding, and its circumcentre (the next candidate) makes
        // a 180° − target angle with the edge's far end.
        let c = off_center(p, self.target_angle_deg + OFF_CENTRE_MARGIN_DEG, |k| self.size[tri[k]])?;
        // Hidden behind a boundary edge: that edge is in the way.
        if let Some(edge) = self.first_blocking_edge(centroid, c) {
            return self.apex_of(edge);
        }
        if !self.domain.contains(c) {
            return None;
        }
        if let Some(edge) = self.guard.encroached(c) {
            // The edge's ideal partner first; failing that, the point itself if every edge whose
            // disk it enters would still make an acceptable triangle with it.
            if let Some(apex) = self.apex_of(edge) {
                return Some(apex);
            }
            if self.guard.spoils(c, self.accept_angle_deg) {
                return None;
            }
        }
        Some(c)
    }

    fn position(&self, i: usize) -> [f64; 2] {
        let v = self.cdt.vertex(FixedVertexHandle::from_index(i));
        [v.position().x, v.position().y]
    }

    fn first_blocking_edge(&self, from: [f64; 2], to: [f64; 2]) -> Option<[usize; 2]> {
        let e = self
            .cdt
            .get_conflicting_edges_between_points(Point2::new(from[0], from[1]), Point2::new(to[0], to[1]))
            .next()?;
        let (a, b) = (e.from().fix().index(), e.to().fix().index());
        self.oriented.get(&(a.min(b), a.max(b))).copied()
    }

    /// The apex of the equilateral triangle on `edge`'s domain side, if it can be inserted.
    fn apex_of(&self, edge: [usize; 2]) -> Option<[f64; 2]> {
        let (a, b) = (self.position(edge[0]), self.position(edge[1]));
        let d = [b[0] - a[0], b[1] - a[1]];
        let h = 0.5 * 3f64.sqrt();
        let apex = [0.5 * (a[0] + b[0]) - h * d[1], 0.5 * (a[1] + b[1]) + h * d[0]];
        let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let just_inside = [0.5 * (a[0] + b[0]) - 1e-3 * d[1], 0.5 * (a[1] + b[1]) + 1e-3 * d[0]];
        if !self.domain.contains(apex) || self.guard.encroached(apex).is_some() {
            return None;
        }
        if self.first_blocking_edge(just_inside, apex).is_some() {
            return None;
        }
        self.insertable(apex, 0.5 * length).then_some(apex)
    }

    /// Inside the triangulation, not on a boundary edge or vertex, and at least `clearance` from
    /// the vertices of the triangle containing it.
    fn insertable(&self, p: [f64; 2], clearance: f64) -> bool {
        match self.cdt.locate(Point2::new(p[0], p[1])) {
            PositionInTriangulation::OnFace(face) => {
                let face = self.cdt.face(face);
                face.vertices().iter().all(|v| {
                    let q = v.position();
                    ((q.x - p[0]).powi(2) + (q.y - p[1]).powi(2)).sqrt() >= clearance
                })
            }
            PositionInTriangulation::OnEdge(edge) => {
                let edge = self.cdt.directed_edge(edge);
                !edge.is_constraint_edge()
                    && edge.vertices().iter().all(|v| {
                        let q = v.position();
                        ((q.x - p[0]).powi(2) + (q.y - p[1]).powi(2)).sqrt() >= clearance
                    })
            }
            _ => false,
        }
    }
}

/// Üngör's off-centre ("Off-centers: a new type of Steiner points for computing size-optimal
/// quality-guaranteed Delaunay triangulations", LATIN 2004): on the bisector of the shortest edge,
/// the point that makes with that edge an isosceles triangle whose apex angle is the target — or
/// nearer, so that this triangle's circumradius also stays within the size at the edge's ends
/// (`size_at(k)` for corner k), else it would be refined again at once — or the circumcentre if
/// that is nearer still.
fn off_center(p: [[f64; 2]; 3], target_angle_deg: f64, size_at: impl Fn(usize) -> f64) -> Option<[f64; 2]> {
    let c = circumcenter(p[0], p[1], p[2])?;
    let len = plain_distance;
    let k = (0..3).min_by(|&i, &j| len(p[i], p[(i + 1) % 3]).total_cmp(&len(p[j], p[(j + 1) % 3])))?;
    let (a, b) = (p[k], p[(k + 1) % 3]);
    let l = len(a, b);
    let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let mut wanted = 0.5 * l / (0.5 * target_angle_deg.to_radians()).tan();
    // Apex at distance d: circumradius (d² + l²/4) / 2d ≤ r  ⇔  d ≤ r + √(r² − l²/4).
    let r = 0.95 * SIZE_RATIO * size_at(k).min(size_at((k + 1) % 3));
    if r * r > 0.25 * l * l {
        // Never nearer than the apex of 180° − 2·target (the other angles then meet the target).
        let nearest = 0.5 * l * (target_angle_deg.to_radians()).tan();
        wanted = wanted.min((r + (r * r - 0.25 * l * l).sqrt()).max(nearest));
    }
    let have = len(m, c);
    if have <= wanted || have == 0.0 {
        return Some(c);
    }
    let t = wanted / have;
    Some([m[0] + t * (c[0] - m[0]), m[1] + t * (c[1] - m[1])])
}

/// Points nearer an edge than this fraction of its length are moved to this distance.
const EDGE_CLEARANCE: f64 = 1e-6;

/// Every inserted point is moved by this fraction of the shortest side of its triangle, in a
/// direction drawn from its serial number. Points placed by rules (apexes over evenly split
/// edges, their mirror images) are otherwise cocircular or collinear, and which diagonal or side
/// the Delaunay predicates then pick follows the input's last bits: the jitter keeps every
/// predicate of the refinement far from zero compared with the rounding of a scaled input, so
/// that the same case in other units gives the same mesh.
const JITTER: f64 = 1e-7;

/// `c` moved by `distance` in the direction drawn from `serial` (splitmix64).
fn jittered(c: [f64; 2], distance: f64, serial: usize) -> [f64; 2] {
    let mut z = (serial as u64).wrapping_add(1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    let angle = (z >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU;
    [c[0] + distance * angle.cos(), c[1] + distance * angle.sin()]
}

/// `c` moved perpendicular to the segment a–b to [`EDGE_CLEARANCE`] × its length on the side
/// of `towards`, when it projects inside the segment nearer than that; None when it is clear.
fn clear_of_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2], towards: [f64; 2]) -> Option<[f64; 2]> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let length2 = d[0] * d[0] + d[1] * d[1];
    if !(length2 > 0.0) {
        return None;
    }
    let length = length2.sqrt();
    let (ca, ta) = ([c[0] - a[0], c[1] - a[1]], [towards[0] - a[0], towards[1] - a[1]]);
    let t = (ca[0] * d[0] + ca[1] * d[1]) / length2;
    let height = (d[0] * ca[1] - d[1] * ca[0]) / length;
    let clearance = EDGE_CLEARANCE * length;
    if !(0.0..=1.0).contains(&t) || !(height.abs() < clearance) {
        return None;
    }
    let side = if d[0] * ta[1] - d[1] * ta[0] >= 0.0 { 1.0 } else { -1.0 };
    let shift = (side * clearance - height) / length;
    Some([c[0] - shift * d[1], c[1] + shift * d[0]])
}

fn circumcenter(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<[f64; 2]> {
    let (bx, by) = (b[0] - a[0], b[1] - a[1]);
    let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
    let d = 2.0 * (bx * cy - by * cx);
    if d == 0.0 {
        return None;
    }
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    let p = [a[0] + (cy * b2 - by * c2) / d, a[1] + (bx * c2 - cx * b2) / d];
    p.iter().all(|v| v.is_finite()).then_some(p)
}

/// Point-in-domain by the even-odd rule over the boundary edges (horizontal ray, half-open rule);
/// the spatial index finds the edges whose height range holds the point.
pub struct EvenOdd {
    segments: Vec<[[f64; 2]; 2]>,
    index: BoxTree<2>,
}

impl EvenOdd {
    pub fn new(points: &[[f64; 2]], edges: &[[usize; 2]]) -> EvenOdd {
        let segments: Vec<[[f64; 2]; 2]> = edges.iter().map(|e| [points[e[0]], points[e[1]]]).collect();
        let index = BoxTree::of_segments(points, edges);
        EvenOdd { segments, index }
    }

    pub fn contains(&self, p: [f64; 2]) -> bool {
        if self.segments.is_empty() || !p[1].is_finite() || !p[0].is_finite() {
            return false;
        }
        let row = Bounds { lo: [f64::NEG_INFINITY, p[1]], hi: [f64::INFINITY, p[1]] };
        let mut inside = false;
        self.index.for_each_overlapping(&row, |i| {
            let [a, b] = self.segments[i];
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if x > p[0] {
                    inside = !inside;
                }
            }
        });
        inside
    }
}

/// The boundary edges' protection disks in the spatial index: which edge a point encroaches upon.
/// An edge's disk is the circumcircle of the equilateral triangle standing on it inside the domain:
/// a vertex inside it would keep that ideal triangle from forming, and leave the edge with a
/// skinny partner (Ruppert uses the smaller diametral circle, but he may split the edge).
struct ProtectionDisks {
    /// Per edge: (protection centre, radius), (diametral centre, radius), the edge, its ends.
    disks: Vec<(([f64; 2], f64), ([f64; 2], f64), [usize; 2], [[f64; 2]; 2])>,
    /// Over the box of both disks of every edge.
    index: BoxTree<2>,
}

impl ProtectionDisks {
    fn new(points: &[[f64; 2]], edges: &[[usize; 2]]) -> ProtectionDisks {
        let disks: Vec<_> = edges
            .iter()
            .map(|e| {
                let (a, b) = (points[e[0]], points[e[1]]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                let k = 1.0 / (2.0 * 3f64.sqrt());
                let centre = [mid[0] - k * d[1], mid[1] + k * d[0]];
                ((centre, length / 3f64.sqrt()), (mid, 0.5 * length), *e, [a, b])
            })
            .collect();
        let boxes = disks
            .iter()
            .map(|(protection, diametral, _, _)| {
                let disk = |&(c, r): &([f64; 2], f64)| Bounds::point(c).expanded(r);
                disk(protection).union(&disk(diametral))
            })
            .collect();
        ProtectionDisks { disks, index: BoxTree::new(boxes) }
    }

    /// Whether p lies in the protection disk of an edge with which it would make a triangle whose
    /// smallest angle is below `accept_angle_deg`.
    fn spoils(&self, p: [f64; 2], accept_angle_deg: f64) -> bool {
        let mut spoiled = false;
        self.index.for_each_overlapping(&Bounds::point(p), |i| {
            let ((m, r), _, _, [a, b]) = self.disks[i];
            let d2 = (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2);
            spoiled |= d2 < r * r && cdt_2d::angles_deg(a, b, p).into_iter().fold(180.0, f64::min) < accept_angle_deg;
        });
        spoiled
    }

    /// The boundary edge of smallest index whose open protection disk contains p.
    fn encroached(&self, p: [f64; 2]) -> Option<[usize; 2]> {
        let mut first: Option<usize> = None;
        self.index.for_each_overlapping(&Bounds::point(p), |i| {
            let ((m, r), _, _, _) = self.disks[i];
            let d2 = (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2);
            if d2 < r * r * (1.0 - 1e-9) && first.is_none_or(|f| i < f) {
                first = Some(i);
            }
        });
        first.map(|i| self.disks[i].2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_shapes::square;
    use crate::geometry::vec2::orient;

    /// The size field of the boundary: each vertex its longest edge.
    fn sizes(points: &[[f64; 2]], edges: &[[usize; 2]], gradation: f64) -> SizeField {
        let mut h = vec![0.0f64; points.len()];
        for e in edges {
            let l = plain_distance(points[e[0]], points[e[1]]);
            h[e[0]] = h[e[0]].max(l);
            h[e[1]] = h[e[1]].max(l);
        }
        SizeField::new(points.iter().zip(&h).map(|(&p, &h)| (p, h)).collect(), gradation)
    }

    fn refine_squares(outer: (f64, usize), inner: (f64, usize)) -> (Vec<[f64; 2]>, Vec<[usize; 2]>, Refined) {
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, [0.0, 0.0], outer.0, outer.1, false);
        square(&mut points, &mut edges, [0.0, 0.0], inner.0, inner.1, true);
        let field = sizes(&points, &edges, 1.2);
        let exempt = vec![false; points.len()];
        let input = RefineInput {
            points: &points,
            edges: &edges,
            sizes: &field,
            exempt: &exempt,
            target_angle_deg: 25.0,
            accept_angle_deg: 20.0,
            max_steiner: 200_000,
        };
        let refined = refine(&input).unwrap();
        (points, edges, refined)
    }

    /// Properties every refinement keeps: counter-clockwise triangles filling exactly the domain,
    /// every boundary edge one triangle's side in its own direction (never split), and the angle
    /// and size targets met but for the triangles reported as given up, which all stand on a
    /// boundary edge.
    fn check(points: &[[f64; 2]], edges: &[[usize; 2]], refined: &Refined, domain_area: f64, gradation: f64) {
        let all: Vec<[f64; 2]> = points.iter().chain(&refined.steiner).copied().collect();
        let mut area = 0.0;
        let mut sides: HashMap<[usize; 2], usize> = HashMap::new();
        let mut below_targets = 0;
        let field = sizes(points, edges, gradation);
        let boundary: HashSet<[usize; 2]> = edges.iter().copied().collect();
        for t in &refined.triangles {
            let p = t.map(|v| all[v]);
            let o = orient(p[0], p[1], p[2]);
            assert!(o > 0.0, "triangle {t:?} is not counter-clockwise");
            area += 0.5 * o;
            for k in 0..3 {
                *sides.entry([t[k], t[(k + 1) % 3]]).or_default() += 1;
            }
            let min_angle = cdt_2d::angles_deg(p[0], p[1], p[2]).into_iter().fold(180.0, f64::min);
            let radius = circumcenter(p[0], p[1], p[2]).map_or(f64::INFINITY, |c| plain_distance(c, p[0]));
            let local = p.iter().map(|&q| field.at(q)).fold(f64::INFINITY, f64::min);
            if min_angle < 25.0 - 1e-9 || radius > SIZE_RATIO * local * (1.0 + 1e-9) {
                below_targets += 1;
                // given up only where a boundary edge, which may not be split, is in the way
                let on_boundary = (0..3).any(|k| boundary.contains(&[t[k], t[(k + 1) % 3]]));
                assert!(on_boundary, "interior triangle {p:?} off the targets: angle {min_angle}, radius {radius}");
            }
        }
        assert!((area - domain_area).abs() <= 1e-12 * domain_area, "area {area} vs {domain_area}");
        for e in edges {
            assert_eq!(sides.get(e), Some(&1), "boundary edge {e:?} is not one triangle's side (split or lost)");
        }
        assert!(refined.complete, "the vertex budget ran out");
        assert_eq!(below_targets, refined.given_up, "triangles off the targets vs reported");
    }

    #[test]
    fn a_square_ring_meets_the_angle_and_size_targets() {
        let (points, edges, refined) = refine_squares((2.0, 8), (0.5, 20));
        check(&points, &edges, &refined, 16.0 - 1.0, 1.2);
        // the frame's edges (0.5) are longer than the size graded from the hole allows there
        // (≈ 0.35), so the triangles on some of its 32 edges stay too large
        assert!(refined.given_up <= 20, "{}", refined.given_up);
        assert!(refined.steiner.len() > 100);
    }

    #[test]
    fn mixed_scales_refine_in_a_bounded_number_of_points() {
        // wall edges of 1e-4 inside a far field of edges 1e3: a ratio of 1e7
        let (points, edges, refined) = refine_squares((1e4, 10), (2e-3, 10));
        check(&points, &edges, &refined, 4e8 - 1.6e-5, 1.2);
        // the size grows by 20% per element: a few hundred layers of triangles, not 1e7
        assert!(refined.triangles.len() < 20_000, "{} triangles", refined.triangles.len());
    }

    #[test]
    fn scaling_by_a_power_of_two_scales_the_mesh_exactly() {
        let (_, _, unit) = refine_squares((2.0, 8), (0.5, 20));
        let s = 8192.0;
        let (_, _, scaled) = refine_squares((2.0 * s, 8), (0.5 * s, 20));
        assert_eq!(unit.triangles, scaled.triangles);
        let back: Vec<[f64; 2]> = scaled.steiner.iter().map(|p| [p[0] / s, p[1] / s]).collect();
        assert_eq!(unit.steiner, back);
    }
}
