// Parts of the temple scene.

/// A fluted column of height `h`: a cylinder with `n` grooves cut around it.
fn column(h, n) {
    let shaft = capped_cylinder(h / 2.0, 0.22).translate(0.0, h / 2.0, 0.0);
    let groove = capped_cylinder(h / 2.0 - 0.1, 0.05).translate(0.24, h / 2.0, 0.0).repeat_polar(n);
    let base = round_box([0.3, 0.06, 0.3], 0.02).translate(0.0, 0.06, 0.0);
    let cap = round_box([0.3, 0.06, 0.3], 0.02).translate(0.0, h - 0.06, 0.0);
    (shaft - groove) | base | cap
}

/// Stone.
export const MARBLE = #{ color: rgb(0.88, 0.85, 0.8), specular: 0.25 };
