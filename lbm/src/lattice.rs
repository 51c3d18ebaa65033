//! The D3Q19 velocity set.
//!
//! One table of discrete velocities $\mathbf c_i$; the weights $w_i$, the
//! opposite directions $\bar i$ and the isotropy constants are derived from it.
//! Lattice units: $\Delta x = \Delta t = 1$, sound speed $c_s^2 = 1/3$.

/// Number of discrete velocities.
pub const Q: usize = 19;

/// Squared lattice sound speed, $c_s^2 = 1/3$.
pub const CS2: f64 = 1.0 / 3.0;

/// Discrete velocities: rest, 6 axis neighbours, 12 edge diagonals.
pub const C: [[i32; 3]; Q] = [
    [0, 0, 0],
    [1, 0, 0],
    [-1, 0, 0],
    [0, 1, 0],
    [0, -1, 0],
    [0, 0, 1],
    [0, 0, -1],
    [1, 1, 0],
    [-1, -1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [1, 0, 1],
    [-1, 0, -1],
    [1, 0, -1],
    [-1, 0, 1],
    [0, 1, 1],
    [0, -1, -1],
    [0, 1, -1],
    [0, -1, 1],
];

const fn weight_of(c: [i32; 3]) -> f64 {
    match c[0] * c[0] + c[1] * c[1] + c[2] * c[2] {
        0 => 1.0 / 3.0,
        1 => 1.0 / 18.0,
        _ => 1.0 / 36.0,
    }
}

const fn build_weights() -> [f64; Q] {
    let mut w = [0.0; Q];
    let mut i = 0;
    while i < Q {
        w[i] = weight_of(C[i]);
        i += 1;
    }
    w
}

const fn build_opposite() -> [usize; Q] {
    let mut o = [0; Q];
    let mut i = 0;
    while i < Q {
        let mut j = 0;
        while j < Q {
            if C[j][0] == -C[i][0] && C[j][1] == -C[i][1] && C[j][2] == -C[i][2] {
                o[i] = j;
            }
            j += 1;
        }
        i += 1;
    }
    o
}

/// Weights $w_i$ from $|\mathbf c_i|^2$: 1/3, 1/18, 1/36.
pub const W: [f64; Q] = build_weights();

/// Opposite direction: $\mathbf c_{\bar i} = -\mathbf c_i$.
pub const OPP: [usize; Q] = build_opposite();

/// $\mathbf c_i$ as floating point.
pub const CF: [[f64; 3]; Q] = {
    let mut cf = [[0.0; 3]; Q];
    let mut i = 0;
    while i < Q {
        cf[i] = [C[i][0] as f64, C[i][1] as f64, C[i][2] as f64];
        i += 1;
    }
    cf
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropy_up_to_fourth_order() {
        let s: f64 = W.iter().sum();
        assert!((s - 1.0).abs() < 1e-15);
        for a in 0..3 {
            for b in 0..3 {
                let m2: f64 = (0..Q).map(|i| W[i] * CF[i][a] * CF[i][b]).sum();
                let want = if a == b { CS2 } else { 0.0 };
                assert!((m2 - want).abs() < 1e-15, "second moment {a}{b}");
                let m1: f64 = (0..Q).map(|i| W[i] * CF[i][a]).sum();
                assert!(m1.abs() < 1e-15);
            }
        }
        // sum w c_x^2 c_y^2 = cs^4, sum w c_x^4 = 3 cs^4
        let xxyy: f64 = (0..Q)
            .map(|i| W[i] * CF[i][0].powi(2) * CF[i][1].powi(2))
            .sum();
        let xxxx: f64 = (0..Q).map(|i| W[i] * CF[i][0].powi(4)).sum();
        assert!((xxyy - CS2 * CS2).abs() < 1e-15);
        assert!((xxxx - 3.0 * CS2 * CS2).abs() < 1e-15);
    }

    #[test]
    fn opposite_is_an_involution() {
        for i in 0..Q {
            assert_eq!(OPP[OPP[i]], i);
            for a in 0..3 {
                assert_eq!(C[OPP[i]][a], -C[i][a]);
            }
        }
    }
}
