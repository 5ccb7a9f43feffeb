// Shared parts of the example scenes: `import "lib/floor.rhai" as floor;`

/// The grey checker floor of the standard scenes.
fn checker_floor() {
    #{ color: rgb(0.75, 0.75, 0.75), specular: 0.05, pattern: checker(rgb(0.3, 0.3, 0.3), 1.0) }
}

/// The ground plane y = 0 with the checker floor.
fn ground() {
    plane().material(checker_floor())
}
