//! The CWBVH of the `obvhs` crate as an [`Intersector`] (`--accel obvhs`, the default
//! backend): f32 nodes, our own f64 primitive tests.

use glam::{UVec2, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::{bvh2_to_cwbvh::bvh2_to_cwbvh, node::CwBvhNode, CwBvh, Traversal};
use obvhs::ploc::PlocBuilder;
use obvhs::ray::Ray as BvhRay;
use obvhs::{Boundable, BvhBuildParams};

use super::{traceable, Hit, Intersector};
use crate::math::{Ray, Vec3};
use crate::shape::Geometry;

/// One BVH primitive as traversal reads it, in BVH order: a triangle's vertex indices
/// (read straight from the mesh's positions, one load fewer than through its index
/// array), a face of a mesh of parallelograms (a `rectangle`'s or a `cube`'s: one test
/// where its two triangles took two), or an analytic shape, tested through its
/// [`Geometry`]. 20 bytes; copying each triangle's f64 vertices into the record instead
/// (80 bytes) measured 0.77× on a 1M-triangle mesh (cache misses; shared vertices stay in
/// cache). See ARCHITECTURE.md.
#[derive(Clone, Copy)]
struct Prim {
    /// The triangle's vertex indices (unused for faces and analytic shapes).
    v: [u32; 3],
    /// Shape index; the high bit marks an analytic shape, the next a face.
    shape: u32,
    /// Primitive within the shape (a face's: the face).
    prim: u32,
}

const ANALYTIC: u32 = 1 << 31;
const FACE: u32 = 1 << 30;

impl Prim {
    /// The distance to the primitive along `ray`, and the primitive of its shape hit (a
    /// face's triangle), if hit.
    #[inline(always)]
    fn hit(&self, shapes: &[Geometry], ray: &Ray) -> Option<(f64, u32)> {
        match &shapes[self.shape() as usize] {
            Geometry::Mesh(m) if self.shape & (ANALYTIC | FACE) == 0 => m
                .intersect_indexed(self.v, ray, 0.0)
                .map(|t| (t, self.prim)),
            Geometry::Mesh(m) if self.shape & FACE != 0 => {
                m.intersect_face(self.prim as usize, ray, 0.0)
            }
            g => g
                .intersect(self.prim as usize, ray, 0.0)
                .map(|t| (t, self.prim)),
        }
    }

    #[inline(always)]
    fn shape(&self) -> u32 {
        self.shape & !(ANALYTIC | FACE)
    }
}

/// Primitives the BVH holds for `g`: a mesh of parallelograms its faces, any other shape
/// its primitives.
fn bvh_primitives(g: &Geometry) -> usize {
    match g {
        Geometry::Mesh(m) if m.faces() > 0 => m.faces(),
        _ => g.primitive_count(),
    }
}

/// Bounds of BVH primitive `p` of `g` (see [`bvh_primitives`]).
fn bvh_bounds(g: &Geometry, p: usize) -> (Vec3, Vec3) {
    match g {
        Geometry::Mesh(m) if m.faces() > 0 => m.face_bounds(p),
        _ => g.bounds(p),
    }
}

/// Which shapes a BVH is built over (by index in the scene's shapes).
type Selected<'a> = &'a dyn Fn(usize) -> bool;

/// Every shape.
const ALL: Selected<'static> = &|_| true;

/// Where each shape's primitives start in the global primitive numbering (shape by
/// shape, in primitive order; a shape not `selected` holds none), and the total.
fn shape_starts(shapes: &[Geometry], selected: Selected<'_>) -> (Vec<u32>, u32) {
    let mut starts = Vec::with_capacity(shapes.len());
    let mut next = 0u32;
    for (s, g) in shapes.iter().enumerate() {
        starts.push(next);
        if selected(s) {
            next += bvh_primitives(g) as u32;
        }
    }
    (starts, next)
}

/// The primitives each shape brings, from [`shape_starts`]'s `(starts, n)`.
fn shape_counts<'a>(starts: &'a [u32], n: u32) -> impl Iterator<Item = usize> + 'a {
    let ends = starts.iter().skip(1).copied().chain(std::iter::once(n));
    starts.iter().zip(ends).map(|(&a, b)| (b - a) as usize)
}

/// The (shape, primitive) of global primitive `i`: the last shape starting at or before
/// `i` that holds primitives (a table of 8 bytes per primitive held through the build was
/// 2.5% of its peak).
fn locate(starts: &[u32], i: u32) -> (usize, u32) {
    let s = starts.partition_point(|&first| first <= i) - 1;
    (s, i - starts[s])
}

/// The padded f32 box of primitive `p` of `g`, global primitive `i`, as obvhs builds from
/// it (padded so that rounding never cuts the primitive off).
///
/// Each of the six sides gets its own pad, varied a little by a hash of the primitive's
/// index: obvhs's PLOC merges mutual nearest neighbours, and among identical boxes (many
/// copies of one triangle) every cost ties, each node picks its right-hand neighbour, one
/// pair merges per sweep and the build is quadratic (40k copies took 55 s). Distinct sides
/// keep the unions of merged clusters distinct too.
fn padded_box(g: &Geometry, p: u32, i: u32) -> PrimBox {
    let (lo, hi) = bvh_bounds(g, p as usize);
    let k = 6 * u64::from(i);
    let side = |v: Vec3, sign: f64, first: u64| {
        let j = |a: u64| sign * (1.0 + 10.0 * hash_unit(k + first + a));
        let jit = Vec3::new(j(0), j(1), j(2));
        let v = v + v.map(f64::abs) * jit * 1e-6 + jit * 1e-7;
        glam::Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
    };
    PrimBox(Aabb::new(side(lo, -1.0, 0), side(hi, 1.0, 3)))
}

/// The padded boxes of the global primitives `ids`, in that order. Straight into obvhs's
/// box type: a second array of boxes would add 24 bytes per primitive to the peak.
fn padded_boxes(shapes: &[Geometry], starts: &[u32], ids: &[u32]) -> Vec<PrimBox> {
    ids.iter()
        .map(|&i| {
            let (s, p) = locate(starts, i);
            padded_box(&shapes[s], p, i)
        })
        .collect()
}

/// Global primitive `i` as traversal reads it.
fn prim_of(shapes: &[Geometry], starts: &[u32], i: u32) -> Prim {
    let (s, p) = locate(starts, i);
    match &shapes[s] {
        Geometry::Mesh(m) if m.faces() > 0 => Prim {
            v: [0; 3],
            shape: s as u32 | FACE,
            prim: p,
        },
        Geometry::Mesh(m) => Prim {
            v: m.indices[p as usize],
            shape: s as u32,
            prim: p,
        },
        _ => Prim {
            v: [0; 3],
            shape: s as u32 | ANALYTIC,
            prim: p,
        },
    }
}

/// The global primitives `order` as traversal reads them.
fn prims_in_order(
    shapes: &[Geometry],
    starts: &[u32],
    order: impl Iterator<Item = u32>,
) -> Vec<Prim> {
    order.map(|i| prim_of(shapes, starts, i)).collect()
}

/// Scenes of this many primitives or more are built in chunks (see [`ObvhsBvh::build`]).
/// Below it a chunked build saves little memory in all (under 60 MB) and costs some
/// traversal speed (the cells' boundaries: 1.8% more intersection instructions on a 1M
/// torus, 4.2% on the 1.1M bunny).
pub const CHUNKED_FROM: usize = 1 << 18;

/// At most this many primitives per chunk of a chunked build: the build's peak memory
/// over what it keeps grows with it (a 1M-triangle torus peaked at 93, 98 and 122 MiB
/// with chunks of 2^15, 2^16 and 2^17), and traversal speed falls as it shrinks.
pub const CHUNK_PRIMS: usize = 1 << 15;

/// A primitive is *large* when its box is longer, along some axis, than this fraction of
/// the scene's: such primitives are built into chunks of their own, so that a floor
/// under a fine mesh does not stretch one chunk's box over the whole scene.
const LARGE: f64 = 1.0 / 32.0;

/// The global primitives in chunks of at most `chunk` each: large primitives first, then
/// the others, each group in Morton order of the primitives' box centres (10 bits per
/// axis over the centres' bounds) and cut into Morton cells ([`morton_cells`]; cutting
/// the order into runs of `chunk` instead traced a 1M-triangle mesh 6% slower, the runs'
/// boxes overlapping more). Holds 8 bytes per primitive while it sorts.
fn chunk_order(
    shapes: &[Geometry],
    (starts, n): (&[u32], u32),
    chunk: usize,
) -> (Vec<u32>, Vec<std::ops::Range<usize>>) {
    let counts: Vec<usize> = shape_counts(starts, n).collect();
    let n = n as usize;
    let (mut clo, mut chi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    let (mut slo, mut shi) = (clo, chi);
    for (g, &count) in shapes.iter().zip(&counts) {
        for p in 0..count {
            let (lo, hi) = bvh_bounds(g, p);
            let c = (lo + hi) * 0.5;
            clo = clo.zip(c, f64::min);
            chi = chi.zip(c, f64::max);
            slo = slo.zip(lo, f64::min);
            shi = shi.zip(hi, f64::max);
        }
    }
    let large_side = (shi - slo) * LARGE;
    let scale = (chi - clo).map(|e| if e > 0.0 { 1023.0 / e } else { 0.0 });
    // Key: large bit, then the Morton code, then the primitive (so the order is total).
    let mut keys = Vec::with_capacity(n);
    let mut i = 0u64;
    for (g, &count) in shapes.iter().zip(&counts) {
        for p in 0..count {
            let (lo, hi) = bvh_bounds(g, p);
            let q = ((lo + hi) * 0.5 - clo) * scale;
            let cell = |v: f64| (v.clamp(0.0, 1023.0) as u32).min(1023);
            let code = morton3(cell(q.x), cell(q.y), cell(q.z));
            let ext = hi - lo;
            let large = ext.x > large_side.x || ext.y > large_side.y || ext.z > large_side.z;
            let small = u64::from(!large) << 62;
            keys.push(small | u64::from(code) << 32 | i);
            i += 1;
        }
    }
    keys.sort_unstable();
    let large = keys.partition_point(|&k| k >> 62 == 0);
    let mut ranges = Vec::new();
    morton_cells(&keys, 0..large, 61, chunk, &mut ranges);
    morton_cells(&keys, large..n, 61, chunk, &mut ranges);
    let order = keys.into_iter().map(|k| k as u32).collect();
    (order, ranges)
}

/// Cuts the sorted `keys[range]`, which agree on the bits above `bit`, into Morton cells
/// of at most `chunk` keys: split where `bit` turns on, down to bit 32 (the Morton
/// code's lowest); a run of equal codes longer than `chunk` is cut by count.
fn morton_cells(
    keys: &[u64],
    range: std::ops::Range<usize>,
    bit: u32,
    chunk: usize,
    out: &mut Vec<std::ops::Range<usize>>,
) {
    if range.is_empty() {
        return;
    }
    if range.len() <= chunk {
        out.push(range);
        return;
    }
    if bit < 32 {
        let mut s = range.start;
        while s < range.end {
            let e = (s + chunk).min(range.end);
            out.push(s..e);
            s = e;
        }
        return;
    }
    let mid = range.start + keys[range.clone()].partition_point(|&k| k >> bit & 1 == 0);
    morton_cells(keys, range.start..mid, bit - 1, chunk, out);
    morton_cells(keys, mid..range.end, bit - 1, chunk, out);
}

/// Interleaves the low 10 bits of `x`, `y`, `z` into a 30-bit Morton code.
fn morton3(x: u32, y: u32, z: u32) -> u32 {
    fn spread(mut v: u32) -> u32 {
        v &= 0x3ff;
        v = (v | v << 16) & 0x0300_00ff;
        v = (v | v << 8) & 0x0300_f00f;
        v = (v | v << 4) & 0x030c_30c3;
        (v | v << 2) & 0x0924_9249
    }
    spread(x) << 2 | spread(y) << 1 | spread(z)
}

/// obvhs's `build_cwbvh` over `boxes` (PLOC, reinsertion, conversion to the 8-wide CWBVH,
/// with `medium_build`'s settings, and in debug builds its validation), done here step by
/// step so that a release build frees the boxes before the conversion (its table of
/// decisions alone is 56 bytes per binary node). `max_leaf` primitives at most per leaf.
fn cwbvh(boxes: Vec<PrimBox>, max_leaf: u32) -> CwBvh {
    let bvh2 = binary(&boxes);
    #[cfg(not(debug_assertions))]
    drop(boxes);
    let bvh = convert(&bvh2, max_leaf);
    #[cfg(debug_assertions)]
    bvh.validate(&boxes, false);
    bvh
}

/// obvhs's binary BVH over `boxes`: PLOC and reinsertion with `medium_build`'s settings
/// (validated against the boxes in debug builds, as `build_cwbvh` does).
fn binary(boxes: &[PrimBox]) -> Bvh2 {
    let config = BvhBuildParams::medium_build();
    let n = boxes.len() as u32;
    let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
        config.ploc_search_distance,
        boxes,
        (0..n).collect(),
        config.sort_precision,
        config.search_depth_threshold,
    );
    ReinsertionOptimizer::default().run(&mut bvh2, config.reinsertion_batch_ratio, None);
    #[cfg(debug_assertions)]
    bvh2.validate(boxes, false, config.pre_split);
    bvh2
}

/// obvhs's conversion of `bvh2` to the CWBVH, at most `max_leaf` primitives per leaf.
fn convert(bvh2: &Bvh2, max_leaf: u32) -> CwBvh {
    let config = BvhBuildParams::medium_build();
    let mut bvh = bvh2_to_cwbvh(
        bvh2,
        max_leaf.min(config.max_prims_per_leaf).max(1),
        true,
        false,
    );
    // The conversion reserves a node per primitive; far fewer are used.
    bvh.nodes.shrink_to_fit();
    bvh
}

/// A node of the binary tree a chunked build converts last (see [`ObvhsBvh::build`]): the
/// top's tree over the chunks and each chunk's levels above its items, in one arena.
#[derive(Clone, Copy)]
struct Upper {
    aabb: Aabb,
    /// Children (arena indices), or `None` for an item.
    kids: Option<[u32; 2]>,
    /// The item of a leaf: a subtree's index in the converted subtrees' roots, or
    /// [`PRIM_ITEM`] with a global primitive.
    item: u32,
}

/// Marks an [`Upper`] item that is one primitive (its global index in the low bits).
const PRIM_ITEM: u32 = 1 << 31;

/// A chunk's binary subtrees of at most this many primitives are converted to CWBVHs of
/// their own (the items); the levels above them are converted together with the other
/// chunks' and the top's. Measured on the 1M torus and the 1.1M bunny (intersection
/// instructions): 512, 1024, 2048, 4096 and 8192 within 0.5% of each other.
const ITEM_PRIMS: u32 = 2048;

/// Subtrees of at most this many primitives are not items but single primitives, leaves
/// of the levels above: an item costs a node of its own, too much for a few primitives
/// (a chunk of large primitives, a small sibling of a large subtree).
const SMALL_ITEM: u32 = 8;

/// `out[node]`: the primitives under each node of `bvh2` from `node`; returns `node`'s.
fn sizes(bvh2: &Bvh2, node: usize, out: &mut [u32]) -> u32 {
    let nd = bvh2.nodes[node];
    let n = if nd.is_leaf() {
        nd.prim_count
    } else {
        sizes(bvh2, nd.first_index as usize, out) + sizes(bvh2, nd.first_index as usize + 1, out)
    };
    out[node] = n;
    n
}

/// One chunk's binary tree as [`cut`] splits it into items and the levels above.
struct Chunk<'a> {
    bvh2: &'a Bvh2,
    /// Primitives under each node.
    size: &'a [u32],
    /// Global primitive of each of the chunk's primitives.
    ids: &'a [u32],
    /// The first item's index.
    item_base: u32,
}

/// Pushes the levels of `c`'s tree above its items from `node` onto `arena`: a subtree of
/// at most [`ITEM_PRIMS`] primitives is an item (its node pushed onto `items`), one of at
/// most [`SMALL_ITEM`] is split down to its primitives; returns `node`'s arena index.
fn cut(c: &Chunk, node: usize, arena: &mut Vec<Upper>, items: &mut Vec<usize>) -> u32 {
    let nd = c.bvh2.nodes[node];
    let size = c.size[node];
    let up = if nd.is_leaf() && size <= SMALL_ITEM {
        debug_assert_eq!(nd.prim_count, 1, "PLOC's leaves hold one primitive");
        let local = c.bvh2.primitive_indices[nd.first_index as usize];
        Upper {
            aabb: nd.aabb,
            kids: None,
            item: PRIM_ITEM | c.ids[local as usize],
        }
    } else if size <= ITEM_PRIMS && size > SMALL_ITEM {
        items.push(node);
        Upper {
            aabb: nd.aabb,
            kids: None,
            item: c.item_base + items.len() as u32 - 1,
        }
    } else {
        let a = cut(c, nd.first_index as usize, arena, items);
        let b = cut(c, nd.first_index as usize + 1, arena, items);
        Upper {
            aabb: nd.aabb,
            kids: Some([a, b]),
            item: 0,
        }
    };
    arena.push(up);
    arena.len() as u32 - 1
}

/// The subtree of `bvh2` under `root` as a binary BVH of its own (siblings adjacent, as
/// obvhs lays them out), its primitive indices those of `bvh2`.
fn subtree(bvh2: &Bvh2, root: usize) -> Bvh2 {
    let mut out = Bvh2::default();
    out.nodes.push(bvh2.nodes[root]);
    let mut todo = vec![(root, 0usize)];
    while let Some((from, to)) = todo.pop() {
        let nd = bvh2.nodes[from];
        if nd.is_leaf() {
            let first = out.primitive_indices.len() as u32;
            let prims = nd.first_index as usize..(nd.first_index + nd.prim_count) as usize;
            out.primitive_indices
                .extend_from_slice(&bvh2.primitive_indices[prims]);
            out.nodes[to].first_index = first;
        } else {
            let at = out.nodes.len();
            let l = nd.first_index as usize;
            out.nodes.extend_from_slice(&bvh2.nodes[l..l + 2]);
            out.nodes[to].first_index = at as u32;
            todo.push((l, at));
            todo.push((l + 1, at + 1));
        }
    }
    out
}

/// The arena's tree under `root` as a binary BVH whose leaves hold one item each.
fn upper_bvh2(arena: &[Upper], root: u32) -> Bvh2 {
    let mut out = Bvh2::default();
    let node = |u: &Upper| Bvh2Node::new(u.aabb, 0, 0);
    out.nodes.push(node(&arena[root as usize]));
    let mut todo = vec![(root, 0usize)];
    while let Some((from, to)) = todo.pop() {
        let u = arena[from as usize];
        match u.kids {
            None => {
                out.nodes[to].prim_count = 1;
                out.nodes[to].first_index = out.primitive_indices.len() as u32;
                out.primitive_indices.push(u.item);
            }
            Some([a, b]) => {
                let at = out.nodes.len();
                out.nodes.push(node(&arena[a as usize]));
                out.nodes.push(node(&arena[b as usize]));
                out.nodes[to].first_index = at as u32;
                todo.push((a, at));
                todo.push((b, at + 1));
            }
        }
    }
    out
}

/// Pushes the top's binary tree over the chunks from `node` onto `arena`, each leaf
/// (chunk `c`) replaced by the chunk's levels `chunk_roots[c]`; returns its arena index.
fn top_levels(top: &Bvh2, node: usize, chunk_roots: &[u32], arena: &mut Vec<Upper>) -> u32 {
    let nd = top.nodes[node];
    if nd.is_leaf() {
        debug_assert_eq!(nd.prim_count, 1, "PLOC's leaves hold one box");
        return chunk_roots[top.primitive_indices[nd.first_index as usize] as usize];
    }
    let a = top_levels(top, nd.first_index as usize, chunk_roots, arena);
    let b = top_levels(top, nd.first_index as usize + 1, chunk_roots, arena);
    arena.push(Upper {
        aabb: nd.aabb,
        kids: Some([a, b]),
        item: 0,
    });
    arena.len() as u32 - 1
}

/// A number in [0, 1) from `i` (splitmix64's finaliser).
fn hash_unit(i: u64) -> f64 {
    let mut z = i.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / 2f64.powi(64)
}

/// Up to this many primitives, [`ObvhsBvh`] tests every one instead of traversing its
/// tree: a few analytic tests cost less than setting up a traversal (the emitters of a
/// scene lit by a few sphere lights, a scene of a few shapes).
const FLAT: usize = 4;

/// The f32 distance bound of a traversal that must not lose hits at `t` (f64).
fn t_bound(t: f64) -> f32 {
    if t.is_finite() {
        (t as f32) * (1.0 + 1e-6) + 1e-6
    } else {
        f32::INFINITY
    }
}

#[derive(Clone, Copy)]
struct PrimBox(Aabb);

impl Boundable for PrimBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

fn to_f32(v: Vec3) -> glam::Vec3A {
    glam::Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The f32 traversal ray of `ray`, and how far behind `ray`'s origin it starts (a hit
/// at `t` along `ray` lies at `t + back` along it).
fn bvh_ray(ray: &Ray) -> (BvhRay, f64) {
    // Negative zeros become positive ones: obvhs's CWBVH picks the traversal octant from
    // the sign bits, and a direction such as (−0, −0, 1) (the negation of an axis-aligned
    // light direction) then missed everything.
    let d = to_f32(ray.d) + glam::Vec3A::ZERO;
    // The traversal starts a little behind the origin (and ends as far beyond `t_max`):
    // with the origin on a wall's own flat box, obvhs's f32 slab tests lost the adjacent
    // wall when it lay within about 10⁻⁵ (rays leaving a room's corner; 15 of 786k bounce
    // rays in the Cornell box). The primitives are still tested on `ray` itself, in f64.
    let back = 1e-4 * (1.0 + ray.o.map(f64::abs).max_component()) / ray.d.length();
    let br = BvhRay::new(
        to_f32(ray.o - ray.d * back),
        d,
        0.0,
        t_bound(ray.t_max + back),
    );
    (br, back)
}

/// The `obvhs` CWBVH backend.
pub struct ObvhsBvh {
    bvh: CwBvh,
    /// The primitives, in BVH order (leaf slot `id` is `prims[id]`).
    prims: Vec<Prim>,
}

impl ObvhsBvh {
    /// Builds the BVH over every primitive of `shapes`.
    ///
    /// Under [`CHUNKED_FROM`] primitives, one obvhs build over all of them. From there, the
    /// build is chunked to bound its memory (PLOC and the conversion each hold about 240
    /// bytes per primitive while they run, several times what the finished BVH keeps):
    /// the primitives are sorted in Morton order (large ones apart, see [`LARGE`]) and
    /// cut into cells of at most [`CHUNK_PRIMS`]. Each chunk's binary tree is built on its
    /// own and cut into items, subtrees of at most [`ITEM_PRIMS`] primitives, each
    /// converted to a CWBVH alone. A binary tree over the chunks' boxes, with each chunk's
    /// levels above its items under its leaves, is converted last, in one piece, and the
    /// items' roots grafted under its leaves: traversal sees one CWBVH, laid out across
    /// the chunks' boundaries. The hits are the same either way: every candidate
    /// primitive is tested exactly, in f64.
    pub fn build(shapes: &[Geometry]) -> Self {
        Self::build_selected(shapes, ALL)
    }

    /// [`ObvhsBvh::build`] over the primitives of the shapes `selected` picks alone (by
    /// index in `shapes`); its hits name shapes by that index, and it is traced against
    /// the same `shapes`.
    pub fn build_selected(shapes: &[Geometry], selected: Selected<'_>) -> Self {
        let n = shape_starts(shapes, selected).1 as usize;
        let chunk = if n < CHUNKED_FROM { n } else { CHUNK_PRIMS };
        Self::build_chunked_selected(shapes, selected, chunk)
    }

    /// [`ObvhsBvh::build`] with chunks of at most `chunk` primitives (at least 1): for
    /// tests, and to trade build memory against traversal speed.
    pub fn build_chunked(shapes: &[Geometry], chunk: usize) -> Self {
        Self::build_chunked_selected(shapes, ALL, chunk)
    }

    fn build_chunked_selected(shapes: &[Geometry], selected: Selected<'_>, chunk: usize) -> Self {
        let chunk = chunk.max(1);
        let (starts, n) = shape_starts(shapes, selected);
        if n == 0 {
            return Self {
                bvh: CwBvh::default(),
                prims: Vec::new(),
            };
        }
        if n as usize <= chunk {
            let all: Vec<u32> = (0..n).collect();
            let mut bvh = cwbvh(padded_boxes(shapes, &starts, &all), 3);
            drop(all);
            let prims = prims_in_order(shapes, &starts, bvh.primitive_indices.iter().copied());
            // Traversal names leaf slots, which index `prims`: the map is not needed.
            bvh.primitive_indices = Vec::new();
            return Self { bvh, prims };
        }
        let (order, ranges) = chunk_order(shapes, (&starts, n), chunk);
        // The chunks one after the other (each PLOC is parallel inside), so that one
        // chunk's build memory is alive at a time. Each chunk's binary tree is cut into
        // items (subtrees of at most ITEM_PRIMS) and the levels above; each item is
        // converted alone, its nodes but the root going straight into the final array
        // after a place kept for the root (the roots are kept apart). The levels above
        // all items, the top's included, are converted last, together, and the items'
        // roots grafted under its leaves: one conversion lays out the nodes across the
        // chunks' boundaries, so the chunks add no level of their own.
        let mut prims = Vec::with_capacity(n as usize);
        let mut nodes = vec![CwBvhNode::default()];
        let mut roots = Vec::new();
        let mut arena = Vec::new();
        let mut chunk_roots = Vec::with_capacity(ranges.len());
        let mut chunk_boxes = Vec::with_capacity(ranges.len());
        for r in ranges {
            let ids = &order[r];
            let bvh2 = binary(&padded_boxes(shapes, &starts, ids));
            let mut size = vec![0u32; bvh2.nodes.len()];
            sizes(&bvh2, 0, &mut size);
            let c = Chunk {
                bvh2: &bvh2,
                size: &size,
                ids,
                item_base: roots.len() as u32,
            };
            let mut items = Vec::new();
            chunk_roots.push(cut(&c, 0, &mut arena, &mut items));
            chunk_boxes.push(PrimBox(bvh2.nodes[0].aabb));
            for item in items {
                let bvh = convert(&subtree(&bvh2, item), 3);
                let first = prims.len() as u32;
                prims.extend(prims_in_order(
                    shapes,
                    &starts,
                    bvh.primitive_indices
                        .iter()
                        .map(|&local| ids[local as usize]),
                ));
                // Item node j (j ≥ 1) lands at nodes.len() + j − 1.
                let shift = nodes.len() as u32 - 1;
                let moved = |mut node: CwBvhNode| {
                    node.child_base_idx += shift;
                    node.primitive_base_idx += first;
                    node
                };
                roots.push(moved(bvh.nodes[0]));
                nodes.extend(bvh.nodes[1..].iter().copied().map(moved));
            }
        }
        drop(order);
        let top2 = binary(&chunk_boxes);
        let root = top_levels(&top2, 0, &chunk_roots, &mut arena);
        drop(top2);
        let top = convert(&upper_bvh2(&arena, root), 1);
        drop(arena);
        let mut graft = Graft {
            top: &top,
            roots: &roots,
            shapes,
            starts: &starts,
            nodes: &mut nodes,
            prims: &mut prims,
        };
        graft.node(0, 0);
        nodes.shrink_to_fit();
        let bvh = CwBvh {
            nodes,
            primitive_indices: Vec::new(),
            total_aabb: top.total_aabb,
            exact_node_aabbs: None,
            uses_spatial_splits: false,
        };
        Self { bvh, prims }
    }

    /// The number of CWBVH levels (0 when empty): a balanced tree over n primitives has
    /// about log₈ n; a degenerate build shows as a deep one.
    pub fn depth(&self) -> usize {
        if self.bvh.nodes.is_empty() {
            return 0;
        }
        // Down from the root (a chunked build stores nodes before their parents).
        let (mut deepest, mut todo) = (0, vec![(0usize, 1usize)]);
        while let Some((i, d)) = todo.pop() {
            deepest = deepest.max(d);
            let node = &self.bvh.nodes[i];
            for slot in (0..8).filter(|&c| !node.is_child_empty(c) && !node.is_leaf(c)) {
                todo.push((node.child_node_index(slot) as usize, d + 1));
            }
        }
        deepest
    }
}

/// The conversion of a chunked build's levels above its items, laid out into the final
/// node array with the items' roots under its leaves.
struct Graft<'a> {
    top: &'a CwBvh,
    /// The items' roots (already moved to their place in `nodes`).
    roots: &'a [CwBvhNode],
    /// What [`prim_of`] reads a primitive-leaf's record from.
    shapes: &'a [Geometry],
    starts: &'a [u32],
    nodes: &'a mut Vec<CwBvhNode>,
    prims: &'a mut Vec<Prim>,
}

impl Graft<'_> {
    /// Lays out node `old` of `top` at `at`, its inner children in one new block at the
    /// end of `nodes`, recursively. A leaf of `top` holding an item becomes an inner
    /// child, the item's root; one holding a primitive stays a leaf, its primitive
    /// appended to `prims`. CWBVH keeps a node's inner children contiguous in slot order
    /// (inner child in slot i: bit i of `imask`, meta `(24 + i) | 32`) and its leaves'
    /// primitives at `primitive_base_idx` + the offset in their meta's low 5 bits.
    fn node(&mut self, old: usize, at: usize) {
        let src = self.top.nodes[old];
        let mut node = src;
        let base = self.nodes.len();
        let first_prim = self.prims.len();
        let mut inner = Vec::new();
        node.imask = 0;
        let mut count = 0;
        for slot in 0..8 {
            if src.is_child_empty(slot) {
                continue;
            }
            if src.is_leaf(slot) {
                let (first, n) = src.child_primitives(slot);
                debug_assert_eq!(n, 1, "the top's leaves hold one item each");
                let item = self.top.primitive_indices[first as usize];
                if item & PRIM_ITEM != 0 {
                    let offset = (self.prims.len() - first_prim) as u8;
                    node.child_meta[slot] = src.child_meta[slot] & 0b1110_0000 | offset;
                    let p = prim_of(self.shapes, self.starts, item & !PRIM_ITEM);
                    self.prims.push(p);
                    continue;
                }
                self.nodes.push(self.roots[item as usize]);
            } else {
                self.nodes.push(CwBvhNode::default());
                inner.push((src.child_node_index(slot) as usize, base + count));
            }
            count += 1;
            node.imask |= 1 << slot;
            node.child_meta[slot] = (24 + slot as u8) | 0b0010_0000;
        }
        node.child_base_idx = base as u32;
        node.primitive_base_idx = first_prim as u32;
        self.nodes[at] = node;
        for (child, here) in inner {
            self.node(child, here);
        }
    }
}

thread_local! {
    /// This thread's traversal state, reused from ray to ray (a fresh one zeroes its
    /// 256-byte stack first); `None` while a traversal holds it.
    static TRAVERSAL: std::cell::Cell<Option<Box<Traversal>>> = const { std::cell::Cell::new(None) };
}

/// This thread's traversal state set up for `direction` (a fresh one if a traversal holds
/// it); hand it back with [`put_traversal`].
#[inline(always)]
fn take_traversal(direction: Vec3A) -> Box<Traversal> {
    let mut state = TRAVERSAL.take().unwrap_or_default();
    state.reinit(direction);
    state
}

#[inline(always)]
fn put_traversal(state: Box<Traversal>) {
    TRAVERSAL.set(Some(state));
}

impl Intersector for ObvhsBvh {
    fn intersect(&self, shapes: &[Geometry], ray: &Ray) -> Option<Hit> {
        if self.prims.is_empty() || !traceable(ray) {
            return None;
        }
        let mut best: Option<Hit> = None;
        let mut r = *ray;
        if self.prims.len() <= FLAT {
            for prim in &self.prims {
                if let Some((t, p)) = prim.hit(shapes, &r) {
                    r.t_max = t;
                    best = Some(Hit {
                        t,
                        shape: prim.shape(),
                        prim: p,
                    });
                }
            }
            return best;
        }
        let (mut br, back) = bvh_ray(ray);
        // obvhs's `ray_traverse` on a reused state: the ray's far end moves in to each hit.
        let mut state = take_traversal(br.direction);
        let mut node;
        obvhs::traverse!(
            self.bvh,
            node,
            state,
            node.intersect_ray(&br, state.oct_inv4),
            {
                let prim = &self.prims[state.primitive_id as usize];
                if let Some((t, p)) = prim.hit(shapes, &r) {
                    r.t_max = t;
                    best = Some(Hit {
                        t,
                        shape: prim.shape(),
                        prim: p,
                    });
                    let bound = t_bound(t + back);
                    if bound < br.tmax {
                        br.tmax = bound;
                    }
                }
            }
        );
        put_traversal(state);
        best
    }

    fn occluded(&self, shapes: &[Geometry], ray: &Ray) -> bool {
        if self.prims.is_empty() || !traceable(ray) {
            return false;
        }
        if self.prims.len() <= FLAT {
            return self.prims.iter().any(|p| p.hit(shapes, ray).is_some());
        }
        let br = bvh_ray(ray).0;
        // obvhs's `ray_traverse_miss` on a reused state: ends at the first blocker.
        let mut state = take_traversal(br.direction);
        let mut node;
        let blocked = 'blocked: {
            obvhs::traverse!(
                self.bvh,
                node,
                state,
                node.intersect_ray(&br, state.oct_inv4),
                {
                    if self.prims[state.primitive_id as usize]
                        .hit(shapes, ray)
                        .is_some()
                    {
                        break 'blocked true;
                    }
                }
            );
            false
        };
        put_traversal(state);
        blocked
    }

    fn for_each_hit(&self, shapes: &[Geometry], ray: &Ray, shape: u32, f: &mut dyn FnMut(Hit)) {
        if self.prims.is_empty() || !traceable(ray) {
            return;
        }
        self.bvh.ray_traverse_anyhit(bvh_ray(ray).0, |_, id| {
            let prim = &self.prims[id];
            if prim.shape() == shape {
                if let Some((t, p)) = prim.hit(shapes, ray) {
                    f(Hit { t, shape, prim: p });
                }
            }
        });
    }

    fn name(&self) -> &'static str {
        "obvhs-cwbvh"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;
    use crate::shape::mesh::{Mesh, MeshData};

    fn mesh(triangles: u32) -> Geometry {
        mesh_at(triangles, 0.0)
    }

    /// A strip of `triangles` triangles in the plane `z`.
    fn mesh_at(triangles: u32, z: f64) -> Geometry {
        let positions = (0..triangles + 2)
            .map(|i| Vec3::new(f64::from(i), f64::from(i % 2), z))
            .collect();
        let indices = (0..triangles).map(|t| [t, t + 1, t + 2]).collect();
        let data = MeshData {
            positions,
            indices,
            ..MeshData::default()
        };
        Geometry::Mesh(Mesh::new(data, &Transform::IDENTITY, false, true))
    }

    /// A BVH over some of the shapes (the emitters' BVH) holds their primitives alone,
    /// names them by their index among all shapes, and finds each ray's nearest hit among
    /// them, in one build and in chunks.
    #[test]
    fn a_bvh_over_some_shapes_finds_their_hits_alone() {
        // Strips of triangles in the planes z = 0, 1, 2, 3; every second one selected.
        let at = |z: f64, triangles: u32| match mesh(triangles) {
            Geometry::Mesh(m) => {
                let data = MeshData {
                    positions: m
                        .positions
                        .iter()
                        .map(|p| *p + Vec3::new(0.0, 0.0, z))
                        .collect(),
                    indices: m.indices.clone(),
                    ..MeshData::default()
                };
                Geometry::Mesh(Mesh::new(data, &Transform::IDENTITY, false, true))
            }
            _ => unreachable!(),
        };
        let shapes = [at(0.0, 40), at(1.0, 30), at(2.0, 0), at(3.0, 50)];
        let selected: Selected<'_> = &|s| s % 2 == 1;
        for chunk in [5, usize::MAX] {
            let mut hits = 0;
            let bvh = ObvhsBvh::build_chunked_selected(&shapes, selected, chunk);
            assert_eq!(bvh.prims.len(), 80, "chunks of {chunk}");
            assert!(bvh.prims.iter().all(|p| p.shape() == 1 || p.shape() == 3));
            for k in 0..200 {
                // Down from above every plane, and up from below.
                let x = 0.5 + f64::from(k) * 0.2;
                let (z, dz) = if k % 2 == 0 { (5.0, -1.0) } else { (-1.0, 1.0) };
                let ray = Ray::new(Vec3::new(x, 0.4, z), Vec3::new(0.0, 0.0, dz));
                let got = bvh.intersect(&shapes, &ray);
                // Brute force over the selected shapes alone.
                let mut want: Option<Hit> = None;
                let mut r = ray;
                for s in [1usize, 3] {
                    for p in 0..shapes[s].primitive_count() {
                        if let Some(t) = shapes[s].intersect(p, &r, 0.0) {
                            r.t_max = t;
                            want = Some(Hit {
                                t,
                                shape: s as u32,
                                prim: p as u32,
                            });
                        }
                    }
                }
                assert_eq!(
                    got.map(|h| (h.t, h.shape)),
                    want.map(|h| (h.t, h.shape)),
                    "ray {k}, chunks of {chunk}"
                );
                assert_eq!(bvh.occluded(&shapes, &ray), want.is_some());
                hits += usize::from(want.is_some());
            }
            assert!(hits > 100, "{hits} of 200 rays hit");
        }
        // Nothing selected: an empty BVH that hits nothing.
        let none = ObvhsBvh::build_selected(&shapes, &|_| false);
        assert!(none.prims.is_empty());
        assert!(none
            .intersect(
                &shapes,
                &Ray::new(Vec3::new(1.0, 0.4, 5.0), Vec3::new(0.0, 0.0, -1.0))
            )
            .is_none());
    }

    /// Up to [`FLAT`] primitives every one is tested without the tree, beyond it the tree
    /// is traversed; either way each ray's nearest hit (distance, shape and primitive)
    /// and its occlusion are brute force's. Nested and overlapping spheres and crossing
    /// triangles put several hits on most rays, so a pass that kept a later hit instead of
    /// the nearest fails.
    #[test]
    fn few_primitives_are_tested_directly_and_agree_with_the_tree() {
        let sphere = |x: f64, r: f64| {
            Geometry::Sphere(crate::shape::sphere::Sphere {
                center: Vec3::new(x, 0.1 * x, 0.0),
                radius: r,
                flip: false,
                orientation: Transform::IDENTITY,
            })
        };
        // A cube and a rectangle, crossing the spheres: meshes of parallelograms, whose
        // faces the BVH holds where brute force tests their triangles.
        let placed = |data, s: f64| {
            let t = Transform::translate(Vec3::new(0.2, 0.1, -0.3))
                .then_after(&Transform::rotate(Vec3::new(1.0, 1.0, 0.3), 25.0).unwrap())
                .then_after(&Transform::scale(Vec3::splat(s)).unwrap());
            Geometry::Mesh(Mesh::new(data, &t, false, true).as_parallelograms())
        };
        let pool = [
            sphere(0.0, 1.0),
            mesh(2),
            sphere(0.3, 0.5),
            sphere(1.5, 1.2),
            // (Above the first strip's first triangle: coincident primitives tie, and which
            // of them a BVH reports depends on its order.)
            mesh_at(1, 0.05),
            sphere(-1.0, 0.8),
            sphere(0.0, 2.5),
            placed(crate::shape::primitives::cube(), 0.7),
            placed(crate::shape::primitives::rectangle(), 1.6),
        ];
        let mut rng = ocv_estimators::testbed::Rng::new(7, 0);
        let mut next = || rng.uniform();
        for n in 1..=pool.len() {
            let shapes = &pool[..n];
            let bvh = ObvhsBvh::build(shapes);
            let prims: usize = shapes.iter().map(bvh_primitives).sum();
            assert_eq!(bvh.prims.len(), prims);
            let triangles: usize = shapes.iter().map(Geometry::primitive_count).sum();
            // The cube's faces: 6 primitives for its 12 triangles.
            assert_eq!(triangles - prims, if n >= 8 { 6 + (n - 8) } else { 0 });
            let (mut hits, mut nearer) = (0, 0);
            for k in 0..400 {
                let o = Vec3::new(6.0 * next() - 3.0, 6.0 * next() - 3.0, 4.0 * next() - 2.0);
                let target = Vec3::new(3.0 * next() - 1.0, next() - 0.5, next() - 0.5);
                let mut ray = Ray::new(o, (target - o).normalize());
                if k % 3 == 0 {
                    ray.t_max = 4.0 * next();
                }
                let want = crate::accel::BruteForce.intersect(shapes, &ray);
                let got = bvh.intersect(shapes, &ray);
                assert_eq!(
                    got.map(|h| (h.t, h.shape, h.prim)),
                    want.map(|h| (h.t, h.shape, h.prim)),
                    "{n} shapes ({prims} primitives), ray {k}"
                );
                assert_eq!(
                    bvh.occluded(shapes, &ray),
                    want.is_some(),
                    "{n} shapes, ray {k}"
                );
                hits += usize::from(want.is_some());
                // A hit behind the nearest, which a pass keeping the last hit would return.
                if let Some(h) = want {
                    let beyond = Ray::new(ray.at(h.t) + ray.d * 1e-9, ray.d);
                    nearer += usize::from(
                        crate::accel::BruteForce
                            .intersect(shapes, &beyond)
                            .is_some(),
                    );
                }
            }
            assert!(hits > 150, "{n} shapes: {hits} of 400 rays hit");
            assert!(
                n < 3 || nearer > 50,
                "{n} shapes: {nearer} rays with a second hit"
            );
        }
    }

    /// A BVH index names the right (shape, primitive) with empty shapes anywhere, as the
    /// boxes were laid out: shape by shape.
    #[test]
    fn primitive_indices_map_to_their_shapes_past_empty_ones() {
        let shapes = [mesh(0), mesh(2), mesh(0), mesh(0), mesh(3), mesh(0)];
        let (starts, n) = shape_starts(&shapes, ALL);
        assert_eq!(n, 5);
        let prims = prims_in_order(&shapes, &starts, [4, 0, 3, 1, 2].into_iter());
        let got: Vec<_> = prims.iter().map(|p| (p.shape(), p.prim, p.v)).collect();
        assert_eq!(
            got,
            [
                (4, 2, [2, 3, 4]),
                (1, 0, [0, 1, 2]),
                (4, 1, [1, 2, 3]),
                (1, 1, [1, 2, 3]),
                (4, 0, [0, 1, 2]),
            ]
        );
    }

    /// Morton cells cover the keys in order, hold at most `chunk` each, and are cells:
    /// each range's codes share their bits above the highest bit in which its first and
    /// last differ, and no neighbouring range shares that prefix. Runs of one code longer
    /// than a chunk are cut by count.
    #[test]
    fn morton_cells_partition_the_keys_into_cells() {
        let mut keys: Vec<u64> = (0..5000u64)
            .map(|i| {
                let code = u64::from(morton3(
                    (hash_unit(3 * i) * 1024.0) as u32,
                    (hash_unit(3 * i + 1) * 64.0) as u32,
                    3,
                ));
                1 << 62 | code << 32 | i
            })
            .collect();
        keys.extend((5000..5300).map(|i| 1 << 62 | 7 << 32 | i));
        keys.sort_unstable();
        let mut ranges = Vec::new();
        morton_cells(&keys, 0..keys.len(), 61, 100, &mut ranges);
        let mut next = 0;
        for r in &ranges {
            assert_eq!(r.start, next, "ranges cover the keys in order");
            assert!(!r.is_empty() && r.len() <= 100, "{r:?}");
            next = r.end;
        }
        assert_eq!(next, keys.len());
        let code = |k: u64| (k >> 32) & ((1 << 30) - 1);
        let mut by_count = 0;
        for w in ranges.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if code(keys[a.start]) == code(keys[b.end - 1]) {
                by_count += 1; // one code over several chunks
                continue;
            }
            // The cell of `a`: the prefix its codes share; `b`'s first code is outside it.
            let diff = code(keys[a.start]) ^ code(keys[a.end - 1]);
            let cell_bits = 64 - diff.leading_zeros();
            assert_ne!(
                code(keys[a.start]) >> cell_bits,
                code(keys[b.start]) >> cell_bits,
                "{a:?} and {b:?} split a cell"
            );
        }
        assert!(by_count >= 2, "the 300 equal codes are cut by count");
        assert!(ranges.len() > 50);
    }

    /// A chunked build keeps every primitive once, large ones in chunks of their own,
    /// and finds the same nearest hits as one build.
    #[test]
    fn chunked_build_keeps_every_primitive_and_its_hits() {
        let mut shapes = vec![mesh(3000), mesh(0), mesh(40)];
        // A large triangle under the others.
        let big = MeshData {
            positions: vec![
                Vec3::new(-5000.0, -1.0, -5000.0),
                Vec3::new(5000.0, -1.0, -5000.0),
                Vec3::new(0.0, -1.0, 5000.0),
            ],
            indices: vec![[0, 1, 2]],
            ..MeshData::default()
        };
        shapes.push(Geometry::Mesh(Mesh::new(
            big,
            &Transform::IDENTITY,
            false,
            true,
        )));
        let (starts, n) = shape_starts(&shapes, ALL);
        let (order, ranges) = chunk_order(&shapes, (&starts, n), 64);
        assert!(ranges.len() > 40, "{} chunks", ranges.len());
        assert_eq!(
            order[ranges[0].clone()],
            [3040],
            "the large triangle alone, first"
        );
        let bvh = ObvhsBvh::build_chunked(&shapes, 64);
        let mut seen: Vec<_> = bvh.prims.iter().map(|p| (p.shape(), p.prim)).collect();
        seen.sort_unstable();
        let want: Vec<_> = (0..3000)
            .map(|p| (0, p))
            .chain((0..40).map(|p| (2, p)))
            .chain([(3, 0)])
            .collect();
        assert_eq!(seen, want);
        let one = ObvhsBvh::build_chunked(&shapes, usize::MAX);
        let mut hits = [0; 2];
        for i in 0..500 {
            let x = f64::from(i) * 6.1;
            // Half the rays onto the strips, half past them onto the large triangle.
            let dy = if i % 2 == 0 { -0.1 } else { -0.3 };
            let ray = Ray::new(
                Vec3::new(x, 0.5, 3.0),
                Vec3::new(0.01, dy, -1.0).normalize(),
            );
            let got = bvh.intersect(&shapes, &ray);
            assert_eq!(
                got.map(|h| h.t),
                one.intersect(&shapes, &ray).map(|h| h.t),
                "ray {i}"
            );
            if let Some(h) = got {
                hits[usize::from(h.shape == 3)] += 1;
            }
        }
        assert!(
            hits[0] > 100 && hits[1] > 100,
            "hits on the strips, the large one: {hits:?}"
        );
    }
}
