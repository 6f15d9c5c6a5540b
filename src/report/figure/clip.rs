//! Lines and polygons cut to the plot's rectangle (Liang and Barsky; Sutherland and Hodgman).

pub(super) type Rect = (f64, f64, f64, f64);

pub(super) fn inside((x, y): (f64, f64), (x0, x1, y0, y1): Rect) -> bool {
    x >= x0 && x <= x1 && y >= y0 && y <= y1
}

/// A polyline cut to a rectangle: the pieces inside it (Liang and Barsky, segment by segment).
pub(super) fn clip_polyline(pts: &[(f64, f64)], (x0, x1, y0, y1): Rect) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![];
    let mut open = false;
    for w in pts.windows(2) {
        let ((ax, ay), (bx, by)) = (w[0], w[1]);
        let (dx, dy) = (bx - ax, by - ay);
        let (mut u0, mut u1) = (0.0f64, 1.0f64);
        let mut keep = true;
        for (p, q) in [(-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)] {
            if p == 0.0 {
                if q < 0.0 {
                    keep = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    u0 = u0.max(r);
                } else {
                    u1 = u1.min(r);
                }
            }
        }
        if !keep || u0 > u1 {
            open = false;
            continue;
        }
        let a = (ax + u0 * dx, ay + u0 * dy);
        let b = (ax + u1 * dx, ay + u1 * dy);
        if !(open && u0 == 0.0) {
            out.push(vec![a]);
        }
        out.last_mut().unwrap().push(b);
        open = u1 == 1.0;
    }
    if pts.len() == 1 && inside(pts[0], (x0, x1, y0, y1)) {
        out.push(vec![pts[0]]);
    }
    out
}

/// A polygon cut to a rectangle (Sutherland and Hodgman).
pub(super) fn clip_polygon(pts: &[(f64, f64)], (x0, x1, y0, y1): Rect) -> Vec<(f64, f64)> {
    type Edge = (
        fn((f64, f64), f64) -> bool,
        fn((f64, f64), (f64, f64), f64) -> (f64, f64),
    );
    let at_x = |a: (f64, f64), b: (f64, f64), x: f64| {
        let u = (x - a.0) / (b.0 - a.0);
        (x, a.1 + u * (b.1 - a.1))
    };
    let at_y = |a: (f64, f64), b: (f64, f64), y: f64| {
        let u = (y - a.1) / (b.1 - a.1);
        (a.0 + u * (b.0 - a.0), y)
    };
    let edges: [(Edge, f64); 4] = [
        ((|p, v| p.0 >= v, at_x), x0),
        ((|p, v| p.0 <= v, at_x), x1),
        ((|p, v| p.1 >= v, at_y), y0),
        ((|p, v| p.1 <= v, at_y), y1),
    ];
    let mut poly = pts.to_vec();
    for ((keep, cut), v) in edges {
        let mut next = vec![];
        for k in 0..poly.len() {
            let (a, b) = (poly[(k + poly.len() - 1) % poly.len()], poly[k]);
            match (keep(a, v), keep(b, v)) {
                (true, true) => next.push(b),
                (true, false) => next.push(cut(a, b, v)),
                (false, true) => {
                    next.push(cut(a, b, v));
                    next.push(b);
                }
                (false, false) => {}
            }
        }
        poly = next;
        if poly.is_empty() {
            break;
        }
    }
    poly
}
