//! The global search: a time-dependent Dijkstra search over a regular grid of nodes in the
//! plane, aligned with the straight line so that the start and the goal are nodes, with edges
//! to the 16 neighbours of a 5 x 5 stencil (headings every 26.6 deg or finer), each edge
//! costed by `cost::Model::leg` from the time its start node is reached. It finds
//! the basin of the optimum (which side of an eddy, which gap between islands); the
//! refinement (`refine.rs`) then makes the route continuous and locally optimal.
//!
//! Nodes where the current cannot be given (outside the data, masked cells: land), outside the
//! region, or inside an avoided polygon are obstacles, and so are edges that cross an avoided
//! polygon or a place without data at their midpoint.

use super::cost::{LegCost, Model};
use super::Geometry;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The stencil: every `(di, dj)` with `|di|, |dj| <= 2` and `gcd(|di|, |dj|) = 1`.
const STENCIL: [(i32, i32); 16] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
    (1, -2),
    (2, -1),
];

/// Number of directions of the stencil.
pub const DIRECTIONS: usize = STENCIL.len();

/// The grid of the search: `origin + h (i e_a + j e_b)` for `i in i0..i0+ni`, `j in j0..j0+nj`;
/// the start is node `(0, 0)`, the goal `(cells, 0)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lattice {
    pub origin: [f64; 2],
    pub ea: [f64; 2],
    pub eb: [f64; 2],
    pub h_m: f64,
    /// Cells along the straight line: the goal's `i`.
    pub cells: i32,
    pub i0: i32,
    pub ni: i32,
    pub j0: i32,
    pub nj: i32,
}

impl Lattice {
    #[inline]
    pub(crate) fn position(&self, i: i32, j: i32) -> [f64; 2] {
        let (a, b) = (self.h_m * i as f64, self.h_m * j as f64);
        [
            self.origin[0] + a * self.ea[0] + b * self.eb[0],
            self.origin[1] + a * self.ea[1] + b * self.eb[1],
        ]
    }
    #[inline]
    fn index(&self, i: i32, j: i32) -> Option<usize> {
        let (ii, jj) = (i - self.i0, j - self.j0);
        (ii >= 0 && ii < self.ni && jj >= 0 && jj < self.nj).then(|| (ii * self.nj + jj) as usize)
    }
    #[inline]
    fn coords(&self, k: usize) -> (i32, i32) {
        let k = k as i32;
        (self.i0 + k / self.nj, self.j0 + k % self.nj)
    }
    /// Number of nodes.
    pub(crate) fn len(&self) -> usize {
        (self.ni * self.nj) as usize
    }
}

/// What the search found.
#[derive(Clone, Debug)]
pub(crate) struct Found {
    /// The nodes' positions from the start, to the goal or (when the goal is beyond the
    /// battery) to the reachable node nearest to it.
    pub route: Vec<[f64; 2]>,
    /// Its cost, time and energy as the search costs them.
    pub cost: LegCost,
    /// Whether the goal was reached.
    pub reached: bool,
    /// Nodes that are not obstacles.
    pub open_nodes: usize,
    /// Nodes settled.
    pub settled: usize,
}

/// Why the search did not reach the goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct NoWay {
    /// The data's time ran out: edges were closed only because the current had no data at
    /// that time, the latest from this time (s).
    pub out_of_time_s: Option<f64>,
}

#[derive(Clone, Copy, PartialEq)]
struct Item {
    cost: f64,
    node: usize,
}
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        // A min-heap on cost; ties by node index so the order is deterministic.
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.node.cmp(&self.node))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Which nodes are open: inside the region, outside every avoided polygon, with current data.
pub(crate) fn open_nodes(lat: &Lattice, geo: &Geometry, model: &Model) -> Vec<bool> {
    (0..lat.len())
        .map(|k| {
            let (i, j) = lat.coords(k);
            let p = lat.position(i, j);
            geo.allows_point(p) && model.water(p, 0.0).is_ok()
        })
        .collect()
}

/// Dijkstra's search from the start node `(0, 0)` to the goal `(cells, 0)`. With `budget_j`, a
/// label whose energy exceeds it is not extended (a goal beyond the battery: the route ends
/// at the settled node nearest to the goal).
pub(crate) fn search(
    lat: &Lattice,
    open: &[bool],
    geo: &Geometry,
    model: &Model,
    budget_j: Option<f64>,
) -> Result<Found, NoWay> {
    let n = lat.len();
    let none = NoWay {
        out_of_time_s: None,
    };
    let start = lat.index(0, 0).ok_or(none)?;
    let goal = lat.index(lat.cells, 0).ok_or(none)?;
    let mut best = vec![f64::INFINITY; n];
    let mut label = vec![LegCost::default(); n];
    let mut parent = vec![usize::MAX; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    best[start] = 0.0;
    heap.push(Item {
        cost: 0.0,
        node: start,
    });
    let mut settled = 0;
    // The latest time at which an edge was closed only because the data had ended there.
    let mut out_of_time: Option<f64> = None;
    let mut nearest = (start, f64::INFINITY, 0.0);
    let goal_p = lat.position(lat.cells, 0);
    while let Some(Item { cost, node }) = heap.pop() {
        if done[node] || cost > best[node] {
            continue;
        }
        done[node] = true;
        settled += 1;
        let (i, j) = lat.coords(node);
        let p = lat.position(i, j);
        let to_goal = (p[0] - goal_p[0]).hypot(p[1] - goal_p[1]);
        if to_goal < nearest.1 || (to_goal == nearest.1 && label[node].energy_j < nearest.2) {
            nearest = (node, to_goal, label[node].energy_j);
        }
        if node == goal {
            break;
        }
        let here = label[node];
        for (di, dj) in STENCIL {
            let Some(next) = lat.index(i + di, j + dj) else {
                continue;
            };
            if done[next] || !open[next] {
                continue;
            }
            let q = lat.position(i + di, j + dj);
            if !geo.allows_leg(p, q) {
                continue;
            }
            let c = match model.leg(p, q, here.time_s, 2) {
                Ok(c) => c,
                Err(super::cost::Blocked::NoData) => {
                    let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
                    if model.water(mid, 0.0).is_ok() && model.water(q, 0.0).is_ok() {
                        out_of_time = Some(out_of_time.map_or(here.time_s, |t| t.max(here.time_s)));
                    }
                    continue;
                }
                Err(_) => continue,
            };
            let l = LegCost {
                cost: here.cost + c.cost,
                time_s: here.time_s + c.time_s,
                energy_j: here.energy_j + c.energy_j,
            };
            if budget_j.is_some_and(|b| l.energy_j > b) {
                continue;
            }
            if l.cost < best[next] {
                best[next] = l.cost;
                label[next] = l;
                parent[next] = node;
                heap.push(Item {
                    cost: l.cost,
                    node: next,
                });
            }
        }
    }
    let reached = done[goal];
    let end = if reached {
        goal
    } else if budget_j.is_some() {
        nearest.0
    } else {
        return Err(NoWay {
            out_of_time_s: out_of_time,
        });
    };
    let mut nodes = vec![end];
    while let Some(&k) = nodes.last() {
        if parent[k] == usize::MAX {
            break;
        }
        nodes.push(parent[k]);
    }
    nodes.reverse();
    let route = nodes
        .iter()
        .map(|&k| {
            let (i, j) = lat.coords(k);
            lat.position(i, j)
        })
        .collect();
    Ok(Found {
        route,
        cost: label[end],
        reached,
        open_nodes: open.iter().filter(|o| **o).count(),
        settled,
    })
}
