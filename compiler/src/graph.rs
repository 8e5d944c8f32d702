//! A small directed graph over dense indices, with cycle finding.
//!
//! Used for `use` cycles between modules, the TRP hierarchy and predicate recursion. Iterative
//! (Tarjan's strongly connected components with an explicit stack), so a deep chain of
//! definitions cannot overflow the stack.

/// Successor lists by node index.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    pub succ: Vec<Vec<usize>>,
}

impl Graph {
    pub fn new(nodes: usize) -> Self {
        Graph {
            succ: vec![Vec::new(); nodes],
        }
    }

    pub fn add_edge(&mut self, from: usize, to: usize) {
        if let Some(s) = self.succ.get_mut(from) {
            if !s.contains(&to) {
                s.push(to);
            }
        }
    }

    /// The strongly connected components, each sorted, in order of their smallest node.
    pub fn components(&self) -> Vec<Vec<usize>> {
        let n = self.succ.len();
        let mut index = vec![usize::MAX; n];
        let mut low = vec![0usize; n];
        let mut on_stack = vec![false; n];
        let mut stack: Vec<usize> = Vec::new();
        let mut next = 0usize;
        let mut out = Vec::new();
        for start in 0..n {
            if index[start] != usize::MAX {
                continue;
            }
            // (node, position in its successor list)
            let mut work: Vec<(usize, usize)> = vec![(start, 0)];
            index[start] = next;
            low[start] = next;
            next += 1;
            stack.push(start);
            on_stack[start] = true;
            while let Some(&mut (v, ref mut pos)) = work.last_mut() {
                if let Some(&w) = self.succ[v].get(*pos) {
                    *pos += 1;
                    if w >= n {
                        continue;
                    }
                    if index[w] == usize::MAX {
                        index[w] = next;
                        low[w] = next;
                        next += 1;
                        stack.push(w);
                        on_stack[w] = true;
                        work.push((w, 0));
                    } else if on_stack[w] {
                        low[v] = low[v].min(index[w]);
                    }
                } else {
                    work.pop();
                    if let Some(&(parent, _)) = work.last() {
                        low[parent] = low[parent].min(low[v]);
                    }
                    if low[v] == index[v] {
                        let mut comp = Vec::new();
                        while let Some(w) = stack.pop() {
                            on_stack[w] = false;
                            comp.push(w);
                            if w == v {
                                break;
                            }
                        }
                        comp.sort_unstable();
                        out.push(comp);
                    }
                }
            }
        }
        out.sort_by_key(|c| c.first().copied().unwrap_or(0));
        out
    }

    /// One cycle per cyclic component (a self-loop counts): the nodes in edge order, starting
    /// at the component's smallest node; the last node has an edge back to the first.
    pub fn cycles(&self) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for comp in self.components() {
            let Some(&first) = comp.first() else { continue };
            if comp.len() == 1 && !self.succ[first].contains(&first) {
                continue;
            }
            if let Some(path) = self.path_within(&comp, first) {
                out.push(path);
            }
        }
        out
    }

    /// A shortest path from `start` back to itself through nodes of `comp` (breadth first).
    fn path_within(&self, comp: &[usize], start: usize) -> Option<Vec<usize>> {
        if self.succ[start].contains(&start) {
            return Some(vec![start]);
        }
        let mut parent: std::collections::HashMap<usize, usize> = Default::default();
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(v) = queue.pop_front() {
            for &w in &self.succ[v] {
                if w == start {
                    let mut path = vec![v];
                    let mut cur = v;
                    while cur != start {
                        cur = *parent.get(&cur)?;
                        path.push(cur);
                    }
                    path.reverse();
                    return Some(path);
                }
                if comp.binary_search(&w).is_ok() && !parent.contains_key(&w) && w != start {
                    parent.insert(w, v);
                    queue.push_back(w);
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_self_loops_and_longer_cycles() {
        let mut g = Graph::new(5);
        g.add_edge(0, 1);
        g.add_edge(1, 2);
        g.add_edge(2, 0);
        g.add_edge(3, 3);
        g.add_edge(2, 4);
        assert_eq!(g.cycles(), vec![vec![0, 1, 2], vec![3]]);
    }

    #[test]
    fn acyclic_graph_has_no_cycles() {
        let mut g = Graph::new(3);
        g.add_edge(0, 1);
        g.add_edge(0, 2);
        g.add_edge(1, 2);
        assert!(g.cycles().is_empty());
    }

    #[test]
    fn a_long_chain_does_not_overflow() {
        let n = 200_000;
        let mut g = Graph::new(n);
        for i in 0..n - 1 {
            g.add_edge(i, i + 1);
        }
        g.add_edge(n - 1, 0);
        assert_eq!(g.cycles()[0].len(), n);
    }
}
