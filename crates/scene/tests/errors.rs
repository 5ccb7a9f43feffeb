//! Bad scripts: each must fail with its exact message at its exact position
//! (`file:line:col`), never with a panic.

use ErrorKind::*;
use sdfray_scene::Limit as L;
use sdfray_scene::{ErrorKind, Limits, Options, SceneError, load, load_str, load_with};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// (script, line, col, kind, message)
const BAD: &[(&str, usize, usize, ErrorKind, &str)] = &[
    // syntax
    (
        "sphere(1",
        1,
        7,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'sphere': this `(` is never closed",
    ),
    ("let = 3;", 1, 5, Syntax, "expecting name of a variable"),
    // a shader's helper that Rhai lacks says how to write it
    ("sphere(clamp(2.0, 0.5, 1.0))", 1, 8, Unknown, "unknown function `clamp` (write `min(max(x, lo), hi)`)"),
    ("sphere(mix(1.0, 2.0, 0.5))", 1, 8, Unknown, "unknown function `mix` (write `a + (b - a) * t`)"),
    // a call left open at a line's end is reported there, not at the next line's start
    (
        "let a = sphere(1.0).translate(vec3(0.0, 1.0, 0.0)\n// c\n\nlet b = 2;\na",
        1,
        50,
        Syntax,
        "expecting `)` to close the call to `translate` opened at 1:30 (or `,` before more arguments)",
    ),
    // (arguments over lines may miss only a `,`: Rhai's message, where it finds it)
    ("sphere(\n  1.0\n  2.0\n)", 3, 3, Syntax, "expecting ',' to separate the arguments to function call 'sphere'"),
    (
        "let a = translate(sphere(1.0),\n  1.0, 2.0, 3.0\nlet b = 2;\na",
        2,
        16,
        Syntax,
        "expecting `)` to close the call to `translate` opened at 1:18 (or `,` before more arguments)",
    ),
    // (and one missing its `,` in the middle of a line is where Rhai finds it)
    ("sphere(1.0 2.0)", 1, 12, Syntax, "expecting ',' to separate the arguments to function call 'sphere'"),
    // a missing `;` is reported where it is missing, not at the next line's start
    (
        "let a = sphere(1.0)\n// the other\n\nlet b = sphere(2.0);\na | b",
        1,
        20,
        Syntax,
        "expecting ';' to terminate this statement",
    ),
    ("let a = sphere(1.0) let b = 2;\na", 1, 21, Syntax, "expecting ';' to terminate this statement"),
    ("let a = sphere(1.0) // the ball\nlet b = 2;\na", 1, 20, Syntax, "expecting ';' to terminate this statement"),
    ("let s = sphere(1);\nsphere(\"abc", 2, 8, Syntax, "open string is not terminated"),
    ("eval(\"sphere(1)\")", 1, 1, Syntax, "`eval` is disabled in scene scripts: write the code directly"),
    // a block comment left open hides the rest of the file: refused where it opens
    (
        "let s = sphere(1.0); /* more parts\nscene(s)",
        1,
        22,
        Syntax,
        "this `/*` comment is never closed, so the rest of the file is inside it (comments nest: each `/*` needs its `*/`)",
    ),
    (
        "let t = \"/*\";\nsphere(1.0) /* a /* nested */ one",
        2,
        13,
        Syntax,
        "this `/*` comment is never closed, so the rest of the file is inside it (comments nest: each `/*` needs its `*/`)",
    ),
    // symbols of other languages
    ("let a = 1 :; 2;\nsphere(1.0)", 1, 11, Syntax, "`:;` is not a symbol of the language (did you mean `::`?)"),
    ("(* a ball *)\nsphere(1.0)", 1, 1, Syntax, "`(* .. *)` is not a comment: comments are `// ..` and `/* .. */`"),
    ("let same = 1 === 1;\nsphere(1.0)", 1, 14, Syntax, "`===` is not an operator: equality is `==`"),
    // a `#` apart from its map's `{`, or as a comment
    (
        "let m = # { x: 1 };\nsphere(1.0)",
        1,
        9,
        Syntax,
        "`#` is not a symbol of the language (an object map opens with `#{`, no space)",
    ),
    (
        "let m = #  { x: 1 };\nsphere(1.0)",
        1,
        9,
        Syntax,
        "`#` is not a symbol of the language (an object map opens with `#{`, no space)",
    ),
    ("# the ball\nsphere(1.0)", 1, 1, Syntax, "`#` does not start a comment: comments are `// ..` and `/* .. */`"),
    ("sphere(1.0) # the ball", 1, 13, Syntax, "`#` does not start a comment: comments are `// ..` and `/* .. */`"),
    (
        "let m = 2 #x;\nsphere(1.0)",
        1,
        11,
        Syntax,
        "`#` is not a symbol of the language: it only opens an object map, `#{ .. }`",
    ),
    // built-ins that could panic, hang or wait past every limit are the script's errors
    (
        "let a = []; for i in 0..21 { a.push(i); }\na.sort(|x, y| \"no\");\nsphere(1.0)",
        2,
        3,
        Value,
        "sort: the function must return a number or true/false, got a string",
    ),
    (
        "let a = [3, 1, 2];\na.sort(|x, y| { a.push(1); x - y });\nsphere(1.0)",
        2,
        3,
        Runtime,
        "`sort` was given a value that is in use: a function it calls may not use the variable that the call is working on",
    ),
    // (among several calls, the one whose function uses the value it works on)
    (
        "let b = [2, 1];\nb.sort(|x, y| x - y);\nlet a = [3, 1, 2];\na.sort(|x, y| { a.push(1); x - y });\nb.sort();\nsphere(1.0)",
        4,
        3,
        Runtime,
        "`sort` was given a value that is in use: a function it calls may not use the variable that the call is working on",
    ),
    (
        "[3, 1].sort_desc(|x, y| x - y);\nsphere(1.0)",
        1,
        8,
        Arguments,
        "`sort_desc` takes nothing (for another order, give sort a function: `a.sort(|x, y| y - x)`), got a function pointer",
    ),
    (
        "[3, 1].sort(1);\nsphere(1.0)",
        1,
        8,
        Arguments,
        "`sort` takes nothing, or a function that compares two elements (`a.sort(|x, y| x - y)`), got an integer",
    ),
    (
        "let f = |x| x + 1;\nf.call(1, 2);\nsphere(1.0)",
        2,
        3,
        Arguments,
        "wrong number of arguments for a closure: got 2, expected |x|",
    ),
    (
        "[1, 2.0].sort();\nsphere(1.0)",
        1,
        10,
        Value,
        "sort: the elements must be of one kind, got an integer and a number",
    ),
    (
        "[sphere(1.0), sphere(2.0)].sort_desc();\nsphere(1.0)",
        1,
        28,
        Value,
        "sort: elements like a shape have no order (sort numbers, strings, characters or booleans, or give sort a function that compares two of them)",
    ),
    ("let a = [3, 1, 2];\na.sort(|x, y| throw \"boom\");\nsphere(1.0)", 2, 15, Runtime, "script threw: boom"),
    ("let s = \"\";\ns.pad(1, \"\");\nsphere(1.0)", 2, 3, Value, "pad: the padding string must not be empty"),
    (
        "sleep(1e30);\nsphere(1.0)",
        1,
        1,
        Unknown,
        "sleep is not available in scene scripts (a script builds a scene once; there is nothing to wait for)",
    ),
    (
        "let t = back_trace();\nsphere(1.0)",
        1,
        9,
        Unknown,
        "back_trace is not available in scene scripts (an error names the calls that led to it)",
    ),
    // a pattern's message names its own parameter, once
    (
        "sphere(1.0).material(#{ pattern: checker(rgb(-1.0, 0.0, 0.0), 1.0) })",
        1,
        34,
        Value,
        "checker: other must be between 0 and 1e6 in every component, got [-1, 0, 0]",
    ),
    (
        "sphere(1.0).material(#{ pattern: checker(rgb(1.0, 0.0, 0.0), 0.0) })",
        1,
        34,
        Value,
        "checker: scale must be positive and finite, got 0",
    ),
    (
        "let r = rng(1);\nr.range(2.0, 1.0);\nsphere(1.0)",
        2,
        3,
        Value,
        "range: lo and hi must be finite with lo at most hi, got 2 and 1",
    ),
    (
        "let a = [3.0, 1.0];\na.sort(|x, y| 0.0 / 0.0);\nsphere(1.0)",
        2,
        3,
        Value,
        "sort: the function returned NaN, which orders nothing",
    ),
    (
        "let t = \"aaaa\";\nlet s = \"\";\ns.pad(400000, \"b\");\nt.replace(\"a\", s);\nsphere(1.0)",
        4,
        3,
        Limit(Some(L::StringSize)),
        "text grew past 1048576 bytes in one value (a string, or the strings of one array or map together); raise the string_size limit",
    ),
    // the f32 note is for values shown, not for the script's own words
    (
        "scene(sphere(1.0)).settings(#{ inf: 1.0 })",
        1,
        20,
        Unknown,
        "settings: unknown key `inf` (keys: march, normals, normal_epsilon, ao, reflections, fog, sky, ambient, tonemap, exposure, spp, shadow_steps)",
    ),
    ("sphere(1.0).translate", 1, 13, Unknown, "`translate` is a method of a shape: call it, as `.translate(..)`"),
    ("vec3(1.0, 2.0, 3.0).w", 1, 21, Unknown, "a vec3 has no property `w` (its properties are x, y and z)"),
    ("let a = [1];\na.length", 2, 3, Unknown, "an array has no property `length` (its length is `len`)"),
    (
        "scene(sphere(1.0)).settings(#{ march: #{ method: \"fixed\", omega: 1.3 } })",
        1,
        20,
        Value,
        "settings.march: omega needs method \"relaxed\" (this map sets method \"fixed\")",
    ),
    // (a value's own name: the single sky colour, relaxation's omega)
    (
        "scene(sphere(1.0)).settings(#{ sky: rgb(-1.0, 0.0, 0.0) })",
        1,
        20,
        Value,
        "settings: sky must be between 0 and 1e6 in every component, got [-1, 0, 0]",
    ),
    (
        "scene(sphere(1.0)).settings(#{ march: #{ method: \"relaxed\", omega: 2.0 } })",
        1,
        20,
        Value,
        "settings: relaxation omega must be in [1, 2), got 2",
    ),
    ("throw [sphere(1.0), 2]", 1, 1, Runtime, "script threw: [shape, 2]"),
    // a thrown value is named in the language's words
    (
        "sphere(1e-46)",
        1,
        1,
        Value,
        "sphere: r must be positive, got 0 (numbers are 32-bit floats: a literal below 1.4e-45 reads as 0)",
    ),
    ("sphere(0.0)", 1, 1, Value, "sphere: r must be positive, got 0"),
    ("throw sphere(1.0)", 1, 1, Runtime, "script threw a shape"),
    (
        "scene(sphere(1.0)).camera(orthographic(vec3(0.0, 0.0, -2.0), vec3(0.0, 0.0, 0.0), 1e39))",
        1,
        27,
        Value,
        "camera: view height must be positive and finite, got inf (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)",
    ),
    (
        "scene(sphere(1.0).material(5)).material(5, 7)",
        1,
        32,
        Arguments,
        "material: m must be a material map #{ color: .. } or a colour, got the integer 7",
    ),
    ("throw |x| x;\nsphere(1.0)", 1, 1, Runtime, "script threw: a closure"),
    (
        "try { sphere(-1.0); } catch (e) { throw `${type_of(e)}: ${e.message}`; }",
        1,
        35,
        Runtime,
        "script threw: error: sphere: r must be positive, got -1",
    ),
    ("throw ao(5, 0.5, 1.0)", 1, 1, Runtime, "script threw an ao setting"),
    ("throw", 1, 1, Runtime, "the script threw an error (a `throw` with no value)"),
    // a figure's view is checked where the script gives it
    (
        "figure(circle(1.0)).view([0.0, 1e9], 1.0)",
        1,
        21,
        Value,
        "view: the region must lie within 1e6 of 0 and be at least 0.0001 high and 4e-4 of how far it reaches, got height 1 about [0, 1e9]",
    ),
    // (within reach, but too narrow for an f32's steps there)
    (
        "figure(circle(1.0)).view([5e5, 0.0], 1.0)",
        1,
        21,
        Value,
        "view: the region must lie within 1e6 of 0 and be at least 0.0001 high and 4e-4 of how far it reaches, got height 1 about [500000, 0]",
    ),
    // Rhai's own words for these, in the language's
    ("Fn(\"\")", 1, 4, Arguments, "`` is not a function's name (Fn takes the name of a function)"),
    (
        "sphere(1.0).materia",
        1,
        13,
        Unknown,
        "a shape has no property `materia` (its values are read through methods: did you mean the method `material(..)`?)",
    ),
    (
        "let s = sphere(1.0);\ns.radius = 2.0;\ns",
        2,
        3,
        Unknown,
        "a shape has no property `radius` to set (its values are made by functions and methods)",
    ),
    ("sphere(1.0)[0]", 1, 12, Arguments, "cannot index into a shape (`[..]` is for arrays, maps and strings)"),
    (
        "sphére(1.0)",
        1,
        1,
        Unknown,
        "unknown variable `sph` (`é` cannot be part of a name: names are ASCII letters, digits and `_`)",
    ),
    ("-sphere(1.0)", 1, 1, Arguments, "`-` cannot be applied to a shape alone: it goes between two, as shape - other"),
    // unknown names
    ("sphree(1)", 1, 1, Unknown, "unknown function `sphree` (did you mean `sphere`?)"),
    // names as near as each other are all suggested
    ("box([1, 1, 1])", 1, 1, Unknown, "unknown function `box` (did you mean `box2` or `box3`?)"),
    ("frobnicate(1)", 1, 1, Unknown, "unknown function `frobnicate`"),
    ("sphere(1).translat(0, 1, 0)", 1, 11, Unknown, "unknown function `translat` (did you mean `translate`?)"),
    ("let radius = 1;\nsphere(radus)", 2, 8, Unknown, "unknown variable `radus` (did you mean `radius`?)"),
    (
        "let r = 1.0;\nfn f() { sphere(r) }\nf()",
        2,
        17,
        Unknown,
        "unknown variable `r` (a function sees only its parameters: pass it in, or make it a `const` and write `global::r`)",
    ),
    (
        "const R = 1.0;\nfn f() { sphere(R) }\nf()",
        2,
        17,
        Unknown,
        "unknown variable `R` (a function sees only its parameters: write `global::R` for the constant)",
    ),
    ("let s = sphere;", 1, 9, Unknown, "unknown variable `sphere` (`sphere` is a function: call it as `sphere(...)`)"),
    ("sphere(PI)", 1, 8, Unknown, "unknown variable `PI` (`PI` is a function: call it as `PI()`)"),
    // a misspelt function without its parentheses: the function is suggested
    (
        "let s = sphre;\ns",
        1,
        9,
        Unknown,
        "unknown variable `sphre` (did you mean the function `sphere`? call it as `sphere(...)`)",
    ),
    // (but a word of the script's own comes first)
    ("let sphra = 1.0;\nsphere(sphre)", 2, 8, Unknown, "unknown variable `sphre` (did you mean `sphere` or `sphra`?)"),
    // argument counts
    ("sphere(1, 2)", 1, 1, Arguments, "`sphere` got 2 arguments, expected sphere(r)"),
    (
        "let s = sphere(1.0);\ns.translate(1, 2)",
        2,
        3,
        Arguments,
        "`translate` got 2 arguments, expected shape.translate(v) or shape.translate(x, y, z)",
    ),
    ("look_at([0, 0, -5])", 1, 1, Arguments, "`look_at` got 1 argument, expected look_at(eye, target, fov = 40.0)"),
    (
        "fn leg(h, r) { capped_cylinder(h, r) }\nleg(1.0)",
        2,
        1,
        Arguments,
        "wrong number of arguments for `leg`: got 1, expected leg(h, r)",
    ),
    // a bracket open to the end of the file is shown where it opens (strings and
    // comments skipped)
    (
        "scene(sphere(1.0)\n  .light(sun([0.0, 1.0, 0.0]))\n",
        1,
        6,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'scene': this `(` is never closed",
    ),
    (
        "let s = \"a ( b\"; // (\nlet c = [sphere(1.0), /* ] */\n  box3([1.0, 1.0, 1.0])\n",
        2,
        9,
        Syntax,
        "expecting ']' to end this array literal: this `[` is never closed",
    ),
    // (block comments nest; a backtick string has no escapes)
    (
        "sphere(1.0\n/* a /* b */ ( */\n",
        1,
        7,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'sphere': this `(` is never closed",
    ),
    (
        "let p = `dir\\`;\nscene(sphere(1.0)\n",
        2,
        6,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'scene': this `(` is never closed",
    ),
    // (a backtick string's `${ }` is code, with strings of its own; a raw string
    // ends at its `"` and as many `#`)
    (
        "let n = 2;\nscene(sphere(1.0), `a ${ \"}\" + `${n})` } (`\n",
        2,
        6,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'scene': this `(` is never closed",
    ),
    (
        "let p = ##\"a \"# ( \"##;\nscene(sphere(1.0)\n",
        2,
        6,
        Syntax,
        "expecting ')' to close the arguments list of this function call 'scene': this `(` is never closed",
    ),
    // argument types
    ("sphere(\"a\")", 1, 1, Arguments, "sphere: r must be a number, got the string \"a\""),
    (
        "sphere(1).translate([1, 2])",
        1,
        11,
        Arguments,
        "translate: a 3D shape needs a vec3 or [x, y, z], got a 2D vector",
    ),
    (
        "box3([1, \"x\", 1])",
        1,
        1,
        Arguments,
        "box3: half must be a vec3 or [x, y, z], got an array of 3 with the string \"x\" at index 1",
    ),
    (
        "scene([sphere(1.0), sphere(0.5)])",
        1,
        1,
        Arguments,
        "scene: shape must be a shape, got an array of 2 (to make one shape of them: union_all(..), or smooth_union_all(.., k))",
    ),
    ("perlin(1).translate(1, 2, 3)", 1, 11, Arguments, "`translate` works on a shape, got a noise"),
    ("sphere(1) | 2", 1, 11, Arguments, "`|` needs a shape on the right, got the integer 2"),
    // the script's own types by their script names
    ("sphere(vec3(1.0, 2.0, 3.0))", 1, 1, Arguments, "sphere: r must be a number, got a vec3 (a vector or a colour)"),
    ("sphere(ao(5, 0.5, 1.0))", 1, 1, Arguments, "sphere: r must be a number, got an ao setting"),
    (
        "sphere(1.0) || sphere(2.0)",
        1,
        1,
        Arguments,
        "expected a bool, got a shape (shapes combine with `|`, `&` and `-`)",
    ),
    ("sphere(1) + sphere(2)", 1, 11, Arguments, "`+` cannot combine a shape and a shape (a union is `a | b`)"),
    ("let v = vec3(1, 2, 3);\nv.x = \"a\";\nsphere(1)", 2, 3, Arguments, "`x` of a vec3 takes a number"),
    // a 2D shape's vector is shown as the script wrote it, with two numbers
    (
        "circle(1.0).translate(vec2(1e10, 1))",
        1,
        13,
        Value,
        "translate: v must be within ±1e9 (past it 32-bit floats overflow inside the distance), got [1e10, 1]",
    ),
    ("circle(1.0).scale_xyz(vec2(0, 1))", 1, 13, Value, "scale_xyz: s must be positive in every component, got [0, 1]"),
    // an operator the table has between shapes, given other values
    ("1.0 - sphere(1)", 1, 5, Arguments, "`-` cannot combine a number and a shape"),
    (
        "vec3(1, 2, 3) - [1.0, 1.0, 1.0]",
        1,
        15,
        Arguments,
        "`-` cannot combine a vec3 and an array (arrays do no arithmetic: make it a `vec3(x, y, z)`)",
    ),
    (
        "1 - [1.0, 2.0]",
        1,
        3,
        Arguments,
        "`-` cannot combine an integer and an array (arrays do no arithmetic: make it a `vec3(x, y, z)` or a `vec2(x, y)`)",
    ),
    (
        "[1.0, 2.0] * vec2(1, 2)",
        1,
        12,
        Arguments,
        "`*` cannot combine an array and a vec2 (arrays do no arithmetic: make it a `vec2(x, y)`)",
    ),
    ("mandelbulb(2.5)", 1, 1, Arguments, "mandelbulb: power must be a whole number, got the number 2.5"),
    (
        "sphere(1).material(\"red\")",
        1,
        11,
        Arguments,
        "material: m must be a material map #{ color: .. }, a colour or a numeric tag, got the string \"red\"",
    ),
    (
        "scene(circle(1))",
        1,
        1,
        Arguments,
        "scene: needs a 3D shape, got a 2D one (extrude or revolve it, or use figure(shape))",
    ),
    ("let n = 1 + 2;\nn", 2, 1, Arguments, "the script must end with a shape, a scene or a figure, got the integer 3"),
    // invalid values
    ("let s = sphere(-1.0);", 1, 9, Value, "sphere: r must be positive, got -1"),
    ("sphere(0.0 / 0.0)", 1, 1, Value, "sphere: r must be finite, got NaN"),
    (
        "sphere(1.0 / 0.0)",
        1,
        1,
        Value,
        "sphere: r must be finite, got inf (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)",
    ),
    (
        "box3(vec3(1.0, 1.0 / 0.0, 1.0))",
        1,
        1,
        Value,
        "box3: half must be finite, got [1, inf, 1] (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)",
    ),
    (
        "scene(sphere(1.0)).settings(#{ march: #{ max_distance: 1e300 } })",
        1,
        20,
        Value,
        "settings: max distance must be positive and finite, got inf (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)",
    ),
    ("box3([1, 1, 1]).scale(0)", 1, 17, Value, "scale: s must be positive, got 0"),
    ("sphere(1).scale_xyz([1, 0, 1])", 1, 11, Value, "scale_xyz: s must be positive in every component, got [1, 0, 1]"),
    // a count out of range gets the count's range, however far out it is
    ("menger(-1)", 1, 1, Value, "menger: iterations must be between 1 and 8, got -1"),
    ("menger(9)", 1, 1, Value, "menger: iterations must be between 1 and 8, got 9"),
    ("mandelbulb(8, 5000000000)", 1, 1, Value, "mandelbulb: iterations must be between 1 and 32, got 5000000000"),
    ("mandelbulb(1, 8)", 1, 1, Value, "mandelbulb: power must be between 2 and 16, got 1"),
    ("perlin(1).fbm(40)", 1, 11, Value, "fbm: octaves must be between 1 and 16, got 40"),
    ("perlin(1).fbm(-40)", 1, 11, Value, "fbm: octaves must be between 1 and 16, got -40"),
    (
        "sphere(0.4).repeat_polar(5000000000)",
        1,
        13,
        Value,
        "repeat_polar: n must be between 1 and 10000, got 5000000000",
    ),
    ("sphere(0.4).repeat_polar(-3)", 1, 13, Value, "repeat_polar: n must be between 1 and 10000, got -3"),
    ("sphere(1).smooth_union(sphere(1), -0.5)", 1, 11, Value, "smooth_union: k must be positive, got -0.5"),
    ("sphere(1) | circle(1)", 1, 11, Value, "union needs a 3D shape, got a 2D one"),
    ("sphere(1).revolve()", 1, 11, Value, "revolve needs a 2D shape, got a 3D one"),
    (
        "plane().twist(1.0)",
        1,
        9,
        Value,
        "twist needs a bounded shape (it derives its Lipschitz bound from the shape's extent)",
    ),
    ("sphere(1).mirror(\"xw\")", 1, 11, Value, "mirror: axes must be letters x, y and z (like \"xz\"), got \"xw\""),
    (
        "sphere(1).rotate([0, 0, 0], 30)",
        1,
        11,
        Value,
        "rotate: axis must be non-zero (a length of at least 1e-6), got [0, 0, 0]",
    ),
    // (an axis's rotation named as called)
    ("sphere(1).rotate_y(0.0 / 0.0)", 1, 11, Value, "rotate_y: degrees must be finite, got NaN"),
    // a rule on several numbers shows what was given, the first bad component of many
    (
        "sphere(0.4).repeat_limited([1, 1, 1], [1, -2, 0.5])",
        1,
        13,
        Value,
        "repeat_limited: count must be non-negative whole numbers up to 10000, got -2",
    ),
    // a count past its own range by far is named against that range (not ±1e9)
    (
        "sphere(0.4).repeat_limited([1, 0, 1], [5e9, 0, 2])",
        1,
        13,
        Value,
        "repeat_limited: count must be non-negative whole numbers up to 10000, got 5e9",
    ),
    // whole numbers past u32 are named against the documented ranges
    ("star(1.0, 5000000000, 2.5)", 1, 1, Value, "star: n must be between 3 and 1000, got 5000000000"),
    (
        "scene(sphere(1)).settings(#{ ao: ao(5000000000) })",
        1,
        34,
        Value,
        "ao: samples must be between 1 and 16, got 5000000000",
    ),
    // (sizes past ±1e9 overflow inside the distance: the normals were NaN)
    (
        "scene(sphere(1)).settings(#{ normal_epsilon: 1e30 })",
        1,
        18,
        Value,
        "settings: normal epsilon must be positive and at most 1e9, got 1e30",
    ),
    (
        "scene(sphere(1)).settings(#{ ao: ao(5, 1e20, 1.0) })",
        1,
        34,
        Value,
        "ao: distance must be positive and at most 1e9, got 1e20",
    ),
    (
        "scene(sphere(1)).settings(#{ spp: 4294967297 })",
        1,
        18,
        Value,
        "settings: samples per pixel must be between 1 and 1024, got 4294967297",
    ),
    (
        "scene(sphere(1)).settings(#{ march: #{ max_steps: 5000000000 } })",
        1,
        18,
        Value,
        "settings: max steps must be between 1 and 1000000, got 5000000000",
    ),
    (
        "scene(sphere(1)).settings(#{ reflections: 4294967297, spp: 4294967297 })",
        1,
        18,
        Value,
        "settings: reflections must be at most 8, got 4294967297",
    ),
    (
        "scene(sphere(1)).settings(#{ spp: 4294967295, shadow_steps: 5000000000 })",
        1,
        18,
        Value,
        "settings: samples per pixel must be between 1 and 1024, got 4294967295",
    ),
    // a whole float past what a whole number reaches is named as such, in short
    (
        "menger(1e20)",
        1,
        1,
        Arguments,
        "menger: iterations must be a whole number, got the number 1e20, past the ±9e15 a whole number may reach",
    ),
    (
        "sphere(1).rotate([1e-30, 0, 0], 30)",
        1,
        11,
        Value,
        "rotate: axis must be non-zero (a length of at least 1e-6), got [1e-30, 0, 0]",
    ),
    ("sphere(1..=5)", 1, 1, Arguments, "sphere: r must be a number, got a range"),
    ("union_all([])", 1, 1, Value, "union_all: shapes must be at least one shape, got none"),
    (
        "global::x::y()",
        1,
        1,
        Unknown,
        "unknown module `global::x` (import it first, under a name of its own: import \"x.rhai\" as x;)",
    ),
    ("circle(0.5).mirror(\"z\")", 1, 13, Value, "mirror in z needs a 3D shape, got a 2D one"),
    (
        "sphere(0.4).repeat_polar(2147483647)",
        1,
        13,
        Value,
        "repeat_polar: n must be between 1 and 10000, got 2147483647",
    ),
    (
        "polygon([[0, 0], [1, 0], [2, 0]])",
        1,
        1,
        Value,
        "polygon: vertices must be spread over more than one line, got 3 vertices on one line",
    ),
    (
        "capped_cylinder_between([1, 2, 3], [1, 2, 3], 0.2)",
        1,
        1,
        Value,
        "capped_cylinder_between: b must be a point at least 1e-9 from a (nearer, 32-bit floats underflow inside the distance), got [1, 2, 3]",
    ),
    ("plane([0, 0, 0], 1)", 1, 1, Value, "plane: n must be a non-zero vector, got [0, 0, 0]"),
    ("sphere(1).material(#{ reflectivity: 2 })", 1, 11, Value, "material: reflectivity must be between 0 and 1, got 2"),
    // (a function that forgot its pattern gives nothing: not taken for "solid")
    (
        "fn stripes() { let s = checker(rgb(0, 0, 0), 1.0); }\nsphere(1).material(#{ pattern: stripes() })",
        2,
        11,
        Arguments,
        "material: pattern must be checker(..), noise_pattern(..) or \"solid\", got nothing (`()`)",
    ),
    (
        "sphere(1).material(#{ colr: 1 })",
        1,
        11,
        Unknown,
        "material: unknown key `colr` (did you mean `color`?) (keys: color, diffuse, specular, shininess, reflectivity, metallic, pattern)",
    ),
    (
        "scene(sphere(1)).settings(#{ fgo: 1 })",
        1,
        18,
        Unknown,
        "settings: unknown key `fgo` (did you mean `fog`?) (keys: march, normals, normal_epsilon, ao, reflections, fog, sky, ambient, tonemap, exposure, spp, shadow_steps)",
    ),
    (
        "scene(sphere(1)).settings(#{ spp: 0 })",
        1,
        18,
        Value,
        "settings: samples per pixel must be between 1 and 1024, got 0",
    ),
    (
        "scene(sphere(1)).settings(#{ march: #{ method: \"spher\" } })",
        1,
        18,
        Value,
        "settings.march: method must be one of \"sphere\", \"relaxed\", \"fixed\", got \"spher\" (did you mean `sphere`?)",
    ),
    (
        "scene(sphere(1)).settings(#{ march: #{ omega: 1.9 } })",
        1,
        18,
        Value,
        "settings.march: omega needs method \"relaxed\" (the method is \"sphere\": set method: \"relaxed\" in this map)",
    ),
    (
        "scene(sphere(1)).camera(look_at([0, 1, 0], [0, 1, 0]))",
        1,
        25,
        Value,
        "camera: eye and target must be at least 1e-6 apart, got 0 apart",
    ),
    (
        "sun([0, 0, 0])",
        1,
        1,
        Value,
        "light: sun direction must be a finite, non-zero vector (a length of at least 1e-6), got [0, 0, 0]",
    ),
    (
        "sphere(1).material(#{ color: rgb(1, 0, 0) });\nsphere(1).material(1)",
        2,
        11,
        Value,
        "material: tag 1 is already used by a material map; use another number (or maps everywhere)",
    ),
    // a numeric tag the material AOV holds exactly, on a shape or a scene
    (
        "sphere(1).material(16777217)",
        1,
        11,
        Value,
        "material: a tag must be a whole number from 0 to 16777216 (the material AOV holds tags as floats, exact that far), got 16777217",
    ),
    (
        "scene(sphere(1).material(16777216)).material(-1, [1, 0, 0])",
        1,
        37,
        Value,
        "material: a tag must be a whole number from 0 to 16777216 (the material AOV holds tags as floats, exact that far), got -1",
    ),
    // errors inside functions point into the function
    (
        "fn leg(h) {\n    capped_cylinder(h, -0.1)\n}\nleg(1.0)",
        2,
        5,
        Value,
        "capped_cylinder: r must be positive, got -0.1",
    ),
    // other run-time errors
    ("throw \"custom\"", 1, 1, Runtime, "script threw: custom"),
    ("let a = [1, 2];\na[5]", 2, 3, Runtime, "index 5 is out of bounds for an array of 2"),
    ("import \"parts\" as p;", 1, 8, Import, "import needs a scene file (this script was not loaded from a file)"),
];

fn run(src: &str, limits: Limits) -> SceneError {
    let opts = Options { limits, ..Options::default() };
    match load_str("bad.rhai", src, &opts) {
        Ok(l) => panic!("script should fail:\n{src}\nbut built {:?}", l.field()),
        Err(e) => e,
    }
}

#[test]
fn bad_scripts_fail_with_their_exact_message_and_position() {
    assert!(BAD.len() >= 25);
    let mut failures = Vec::new();
    for &(src, line, col, kind, msg) in BAD {
        let e = run(src, Limits::default());
        if (e.line, e.col, e.kind, e.message.as_str()) != (line, col, kind, msg) {
            failures.push(format!(
                "{src:?}\n  want {line}:{col} {kind:?} {msg}\n  got  {}:{} {:?} {}",
                e.line, e.col, e.kind, e.message
            ));
        }
        assert_eq!(e.file, "bad.rhai");
        assert!(!e.message.ends_with('.'), "{}", e.message);
        assert!(!e.message.starts_with(|c: char| c.is_uppercase()), "{}", e.message);
    }
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn a_diagnostic_shows_the_line_and_a_caret() {
    let e = run("let a = sphere(1.0);\nlet b = sphere(-1.0);\na | b", Limits::default());
    assert_eq!(
        e.to_string(),
        "bad.rhai:2:9: sphere: r must be positive, got -1\n 2 | let b = sphere(-1.0);\n   |         ^"
    );
    // tabs are kept so that the caret lines up
    let e = run("\tlet b = sphere(-1.0);", Limits::default());
    assert_eq!(
        e.to_string(),
        "bad.rhai:1:10: sphere: r must be positive, got -1\n 1 | \tlet b = sphere(-1.0);\n   | \t        ^"
    );
    // and so does a line with characters a terminal draws two columns wide, or
    // none (a combining accent)
    let e = run("let s = \"日本語\"; let b = sphere(-1.0);", Limits::default());
    let text = e.to_string();
    assert!(text.ends_with(&format!("\n   | {}^", " ".repeat(8 + 8 + 10))), "{text}");
    let e = run("let s = \"e\u{301}\"; let b = sphere(-1.0);", Limits::default());
    let text = e.to_string();
    assert!(text.ends_with(&format!("\n   | {}^", " ".repeat(8 + 3 + 10))), "{text}");
}

#[test]
fn control_characters_print_as_visible_ones_and_the_caret_still_lines_up() {
    // a BEL in the script: the excerpt shows it as ␇, not raw; then a NUL (␀) in
    // the message
    let e = run("let a = \"\u{7}\"; let b = sphere(-1.0); b", Limits::default());
    let text = e.to_string();
    assert!(!text.chars().any(|c| c.is_control() && c != '\n'), "{text:?}");
    let caret = format!("\n   | {}^", " ".repeat(21));
    assert!(text.ends_with(&format!(" 1 | let a = \"\u{2407}\"; let b = sphere(-1.0); b{caret}")), "{text}");
    let e = run("sphere(1.0)\u{0}", Limits::default());
    assert!(e.to_string().starts_with("bad.rhai:1:12: unexpected '\u{2400}'"), "{e}");
    // the message itself keeps the character (for the API's JSON)
    assert!(e.message.contains('\u{0}'), "{:?}", e.message);
    // a right-to-left override would reorder the line on a terminal: shown as �
    let e = run("let y = \"\u{202e}\"; sphere(-1.0)", Limits::default());
    let text = e.to_string();
    assert!(!text.contains('\u{202e}') && text.contains(" 1 | let y = \"\u{fffd}\"; sphere(-1.0)"), "{text:?}");
}

#[test]
fn an_error_at_the_end_of_the_file_shows_the_empty_last_line() {
    // the parse error points just past the final newline: the empty line there
    let e = run("let a = 1 +\n", Limits::default());
    assert_eq!((e.line, e.col, e.source_line.as_deref()), (2, 1, Some("")), "{e}");
    assert!(e.to_string().ends_with("\n 2 | \n   | ^"), "{e}");
}

#[test]
fn scripts_past_the_positions_rhai_can_count_are_refused_where_they_go_past() {
    // Rhai counts lines and columns in 16 bits: past them every error would point
    // at line 65 535, so the script is refused at the first line too many
    let ok_lines = "let a = 1;\n".repeat(65_534) + "sphere(1.0)";
    assert!(load_str("long.rhai", &ok_lines, &Options::default()).is_ok());
    let e = run(&("let a = 1;\n".repeat(69_999) + "sphere(-1.0)"), Limits::default());
    assert_eq!((e.line, e.col, e.kind), (65_536, 1, Limit(None)), "{e}");
    assert_eq!(e.message, "a script may have at most 65535 lines");
    let e = run(&format!("let b = {}sphere(-1.0); b", " ".repeat(70_000)), Limits::default());
    assert_eq!((e.line, e.col, e.kind), (1, 65_536, Limit(None)), "{e}");
    assert_eq!(e.message, "a line may have at most 65535 characters");
    // an imported file too
    let dir = folder("imports-too-long");
    write(&dir, "lib/long.rhai", &"let a = 1;\n".repeat(65_536));
    let p = write(&dir, "main.rhai", "import \"lib/long\" as l;\nsphere(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.line, e.col, e.kind), (1, 8, Limit(None)), "{e}");
    assert!(e.message.ends_with("lib/long.rhai:65536:1: a script may have at most 65535 lines"), "{}", e.message);
}

#[test]
fn the_memory_limit_stops_a_script_that_holds_too_much() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicI64, Ordering};
    // a probe that sees 1 MiB more at every operation
    let seen = Arc::new(AtomicI64::new(0));
    let grows = seen.clone();
    let probe: sdfray_scene::MemoryProbe = Arc::new(move || grows.fetch_add(1 << 20, Ordering::Relaxed));
    let src = "let m = #{};\nfor i in 0..1000 { m[`k${i}`] = i; }\nsphere(1.0)";
    let limits = Limits { memory: 64, ..Limits::default() };
    let opts = Options { limits, memory: Some(probe.clone()), ..Options::default() };
    let e = load_str("big.rhai", src, &opts).unwrap_err();
    assert_eq!(e.kind, Limit(Some(L::Memory)), "{e}");
    assert_eq!(e.message, "the script holds more than 64 MiB of memory; raise the memory limit");
    // it stopped soon after 64 MiB, not at the end
    assert!(seen.load(Ordering::Relaxed) < 80 << 20);
    // a probe that sees nothing new lets it run; and without a probe there is no bound
    let flat: sdfray_scene::MemoryProbe = Arc::new(|| 5 << 30);
    let opts = Options { limits: Limits { memory: 64, ..Limits::default() }, memory: Some(flat), ..Options::default() };
    assert!(load_str("big.rhai", src, &opts).is_ok());
    assert!(
        load_str("big.rhai", src, &Options { limits: Limits { memory: 1, ..Limits::default() }, ..Options::default() })
            .is_ok()
    );
}

#[test]
fn the_deepest_recursion_allowed_runs_on_any_thread() {
    // a 2 MiB thread (tokio's blocking threads) would overflow at a few hundred
    // calls: the script runs on a thread of its own
    let limits = Limits { call_levels: 1000, ..Limits::default() };
    let src = "fn f(n) { if n == 0 { sphere(1.0) } else { f(n - 1) } }\nf(990)";
    let r = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || load_str("deep.rhai", src, &Options { limits, ..Options::default() }).map(|_| ()))
        .unwrap()
        .join()
        .unwrap();
    assert!(r.is_ok(), "{r:?}");
    // the deepest calls with bodies nested as deep as a body may (half of
    // expr_depth: 2 levels a bracket) fit the stack sized for those limits
    // (aborted the process on a fixed 16 MiB stack)
    let deepest = |calls: usize, depth: usize, first: usize| {
        let limits = Limits { call_levels: calls, expr_depth: depth, ..Limits::default() };
        let opts = Options { limits, ..Options::default() };
        // (the most brackets the body's depth limit lets through)
        (0..depth / 4)
            .rev()
            .map(|brackets| {
                let body = (0..brackets).fold("f(n - 1)".to_string(), |b, _| format!("({b} + 1)"));
                let src =
                    format!("fn f(n) {{ if n == 0 {{ 0 }} else {{ {body} }} }}\nlet x = f({first});\nsphere(1.0)");
                load_str("deep.rhai", &src, &opts).map(|_| ())
            })
            .find(|r| !r.as_ref().is_err_and(|e| e.message.starts_with("an expression is nested deeper")))
            .unwrap()
    };
    let worst = |calls: usize, depth: usize| deepest(calls, depth, calls - 10);
    for (calls, depth) in [(1000, 128), (1000, 246), (258, 1000), (64, 1000)] {
        assert!(worst(calls, depth).is_ok(), "{calls} calls, expr_depth {depth}: {:?}", worst(calls, depth));
        // past the limit, the second run that finds the recursive call (under
        // the debugger, which adds to each level's stack) fits too
        let e = deepest(calls, depth, calls + 10).unwrap_err();
        assert_eq!(
            (e.line, e.kind, e.trail.len()),
            (1, Limit(Some(L::CallLevels)), 2),
            "{calls} calls, expr_depth {depth}: {e}"
        );
    }
    // values nested deep are compared and printed recursively, whatever the
    // depth limits: the stack is sized by the size limits too (10 000 levels
    // need about 18 MiB, past the 16 MiB base and call_levels 1's share)
    let limits = Limits { call_levels: 1, ..Limits::default() };
    let src = "let a = [];\nfor i in 0..10000 { a = [a]; }\nlet b = a == a;\nlet s = `${a}`;\nsphere(1.0)";
    assert!(load_str("nested.rhai", src, &Options { limits, ..Options::default() }).is_ok());
    // and size limits raised for long flat arrays reserve no more than the cap
    let wide = Limits { array_size: 100_000_000, ..Limits::default() };
    assert_eq!(wide.value_stack_kib(), sdfray_scene::MAX_VALUE_STACK_KIB);
    assert!(load_str("wide.rhai", "sphere(1.0)", &Options { limits: wide, ..Options::default() }).is_ok());
    // a script the optimizer would take minutes over (each `switch`'s default
    // is optimized twice) compiles at once: the engine does not optimize
    let switches = (0..30).fold("0".to_string(), |b, _| format!("switch x {{ 1 => 1, _ => {b} }}"));
    let t0 = std::time::Instant::now();
    assert!(
        load_str("switch.rhai", &format!("let x = 1;\nlet y = {switches};\nsphere(1.0)"), &Options::default()).is_ok()
    );
    assert!(t0.elapsed() < std::time::Duration::from_secs(20), "hang guard: {:?}", t0.elapsed());
    // and limits whose recursion would outgrow the largest stack are refused up front
    let e = worst(1000, 1000).unwrap_err();
    assert_eq!(e.kind, Limit(None));
    assert!(
        e.message.starts_with("call_levels 1000 with expr_depth 1000 could nest deeper than a script's stack may grow")
            && e.message.ends_with(
                "(with call_levels 1000, expr_depth up to 246; with expr_depth 1000, call_levels up to 258)"
            ),
        "{}",
        e.message
    );
    // past the most a script may nest (set straight in the field), it is the limit
    let limits = Limits { call_levels: 200_000, ..Limits::default() };
    let e = run("fn f(n) { f(n + 1) }\nf(0)", limits);
    assert_eq!(e.message, "functions nest deeper than 1000 calls (endless recursion?), the most a script may nest");
}

#[test]
fn a_long_line_is_cut_to_a_window_around_the_caret() {
    // a bad call between two long arrays, all on one line
    let nums: Vec<String> = (0..300).map(|i| i.to_string()).collect();
    let src = format!("let xs = [{}]; let b = sphere(-1.0); let ys = [{}]; b", nums.join(", "), nums.join(", "));
    let e = run(&src, Limits::default());
    let text = e.to_string();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    // the excerpt is bounded and marked cut at both ends
    assert!(lines[1].chars().count() < 140, "{}", lines[1]);
    assert!(lines[1].starts_with(" 1 | …") && lines[1].ends_with('…'), "{}", lines[1]);
    // and the caret still points at the bad call
    let caret = lines[2].chars().count() - 1;
    let under: String = lines[1].chars().skip(caret).take(12).collect();
    assert_eq!(under, "sphere(-1.0)", "{text}");
}

#[test]
fn a_cancelled_run_stops_at_its_next_operation() {
    use std::sync::atomic::AtomicUsize;
    use std::sync::atomic::{AtomicBool, Ordering};
    let cancel = Arc::new(AtomicBool::new(false));
    // raised by the endless loop's own 100th print, so it is running when it is
    // cancelled; how many prints follow says how soon it stops
    let printed = Arc::new(AtomicUsize::new(0));
    let (raise, count) = (cancel.clone(), printed.clone());
    let opts = Options {
        limits: Limits { operations: u64::MAX, seconds: 600, ..Limits::default() },
        cancel: Some(cancel.clone()),
        on_print: Some(Arc::new(move |_: &str| {
            if count.fetch_add(1, Ordering::Relaxed) + 1 == 100 {
                raise.store(true, Ordering::Relaxed);
            }
        })),
        ..Options::default()
    };
    let e = load_str("c.rhai", "let n = 0;\nloop { n += 1; print(n); }", &opts).unwrap_err();
    assert_eq!((e.kind, e.message.as_str()), (ErrorKind::Cancelled, "the script was cancelled"));
    let n = printed.load(Ordering::Relaxed);
    assert!((100..200).contains(&n), "the loop printed {n} times: it stops within a few operations of the cancel");
    // raised before, the script does not start its work
    let e = load_str("c.rhai", "sphere(1.0)", &opts).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Cancelled);
    cancel.store(false, Ordering::Relaxed);
    assert!(load_str("c.rhai", "sphere(1.0)", &opts).is_ok());
}

#[test]
fn limits_stop_runaway_scripts_and_name_the_flag() {
    let small = Limits { operations: 100_000, ..Limits::default() };
    let e = run("let n = 0;\nloop { n += 1; }", small.clone());
    assert_eq!((e.line, e.kind), (2, Limit(Some(L::Operations))));
    assert_eq!(e.message, "the script ran more than 100000 operations (an endless loop?); raise the operations limit");

    // the functions an array method calls count too (Rhai counts each call from 0)
    for call in [
        "a.map(|x| { let j = 0; while j < 1000 { j += 1; } x })",
        "a.sort(|x, y| { let j = 0; while j < 1000 { j += 1; } x - y })",
    ] {
        let e = run(&format!("let a = [];\nfor i in 0..2000 {{ a.push(i); }}\n{call};\nsphere(1.0)"), small.clone());
        assert_eq!(e.kind, Limit(Some(L::Operations)), "{call}: {}", e.message);
        assert!(e.message.starts_with("the script ran more than 100000 operations"), "{call}: {}", e.message);
    }

    let e = run("fn f(x) { f(x + 1) }\nf(1)", Limits::default());
    assert_eq!((e.line, e.col, e.kind), (1, 11, Limit(Some(L::CallLevels))), "the recursive call, not the first: {e}");
    assert_eq!(e.message, "functions nest deeper than 64 calls (endless recursion?); raise the call_levels limit");

    let e = run("let a = sphere(1);\nfor i in 0..30 { a = a | a; }\na", Limits::default());
    assert_eq!((e.line, e.col, e.kind), (2, 24, Limit(Some(L::Nodes))));
    assert_eq!(e.message, "a shape has more than 200000 nodes; raise the nodes limit");
    // a shape of few nodes and many tape instructions stops at the call that
    // passes the fixed bound, before anything is compiled
    let e = run(
        "let p = mandelbulb(16, 32);\nlet a = [];\nfor i in 0..3000 { a.push(p.translate(i * 3.0, 0.0, 0.0)); }\nunion_all(a)",
        Limits::default(),
    );
    assert_eq!((e.line, e.col), (4, 1), "{e}");
    assert!(e.message.starts_with("shape compiles to more than 4194304 tape instructions"), "{e}");
    // (a limit of one, in the singular)
    let mut one = Limits::default();
    one.apply("nodes=1").unwrap();
    let e = run("sphere(1) | sphere(2)", one);
    assert_eq!(e.message, "a shape has more than 1 node; raise the nodes limit");

    let e = run("let s = \"x\";\nloop { s += s; }", Limits::default());
    assert_eq!((e.line, e.kind), (2, Limit(Some(L::StringSize))));
    assert_eq!(
        e.message,
        "text grew past 1048576 bytes in one value (a string, or the strings of one array or map together); raise the string_size limit"
    );
    // (two strings of 600000 bytes, each under the limit, in one array)
    let e = run(
        "let b = \"a\";\nwhile b.len() < 600000 { b += b; }\nb.truncate(600000);\nlet a = [b, b];",
        Limits::default(),
    );
    assert!(e.message.starts_with("text grew past 1048576 bytes in one value"), "{}", e.message);

    // the clock bounds what operations do not: a loop allowed all the operations
    // it wants stops after its seconds (the bound is a hang guard, far above)
    let t0 = std::time::Instant::now();
    let e = run("let n = 0;\nloop { n += 1; }", Limits { operations: u64::MAX, seconds: 1, ..Limits::default() });
    assert_eq!((e.line, e.kind), (2, Limit(Some(L::Seconds))));
    assert_eq!(e.message, "the script ran longer than 1 second; raise the seconds limit");
    assert!(t0.elapsed() < std::time::Duration::from_secs(20), "{:?}", t0.elapsed());
    // (0 seconds, through the API, is held as the 1 it is named as)
    let e = run("let n = 0;\nloop { n += 1; }", Limits { operations: u64::MAX, seconds: 0, ..Limits::default() });
    assert_eq!(e.message, "the script ran longer than 1 second; raise the seconds limit");

    let e = run("let a = [];\nloop { a.push(1); }", Limits { array_size: 1000, ..Limits::default() });
    assert_eq!((e.line, e.kind), (2, Limit(Some(L::ArraySize))));
    assert_eq!(
        e.message,
        "an array grew longer than 1000 elements (counting those of the arrays inside it); raise the array_size limit"
    );

    let deep = format!("sphere({}1.0{})", "(".repeat(200), ")".repeat(200));
    let e = run(&deep, Limits::default());
    assert_eq!(e.kind, Limit(Some(L::ExprDepth)));
    assert_eq!(
        e.message,
        "an expression is nested deeper than 128 levels (64 in a function's body; each operator of a chain such as `a | b | c` nests one more: join many parts with union_all([..])); raise the expr_depth limit"
    );

    // raising a limit lets the script through
    let mut raised = Limits::default();
    raised.apply("nodes=5000000").unwrap();
    let opts = Options { limits: raised, ..Options::default() };
    load_str("ok.rhai", "let a = sphere(1);\nfor i in 0..18 { a = a | a; }\na", &opts).unwrap();

    // nesting limits stop at what the stack holds, and say so instead of "raise it"
    let mut l = Limits::default();
    assert_eq!(
        l.apply("expr_depth=5000").unwrap_err(),
        "--limit expr_depth can be at most 1000 (deeper nesting overflows the stack), got 5000"
    );
    l.apply("expr_depth=1000").unwrap();
    let deep = format!("sphere({}1.0{})", "(".repeat(1200), ")".repeat(1200));
    let e = run(&deep, l);
    assert_eq!(e.kind, Limit(Some(L::ExprDepth)));
    assert_eq!(
        e.message,
        "an expression is nested deeper than 1000 levels (500 in a function's body; each operator of a chain such as `a | b | c` nests one more: join many parts with union_all([..])), the most a script may nest"
    );
}

#[test]
fn unknown_limits_are_rejected_with_a_suggestion() {
    let mut l = Limits::default();
    assert_eq!(
        l.apply("operation=5").unwrap_err(),
        "unknown limit `operation` (did you mean `operations`?) (limits: operations, call_levels, expr_depth, string_size, array_size, map_size, nodes, memory, seconds)"
    );
    assert_eq!(l.apply("nodes=-3").unwrap_err(), "--limit nodes needs a positive whole number, got \"-3\"");
    assert_eq!(
        l.apply("seconds=99999999999999999999").unwrap_err(),
        "--limit seconds can be at most 18446744073709551615, got \"99999999999999999999\""
    );
    assert_eq!(
        l.apply("nodes").unwrap_err(),
        "--limit needs NAME=N, got \"nodes\" (limits: operations, call_levels, expr_depth, string_size, array_size, map_size, nodes, memory, seconds)"
    );
}

/// A fresh folder under the target directory.
fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn imports_stay_inside_the_scene_folder() {
    let root = folder("imports-confined");
    let dir = root.join("scene");
    std::fs::create_dir_all(&dir).unwrap();
    write(&root, "outside.rhai", "fn x() { sphere(1) }");
    let cases = [
        (
            "import \"../outside.rhai\" as o;\no::x()",
            "cannot import \"../outside.rhai\": only files in the scene's folder and the folders below it can be imported, by a path without `..`",
        ),
        (
            "import \"/etc/passwd\" as o;\no::x()",
            "cannot import \"/etc/passwd\": only files in the scene's folder and the folders below it can be imported, by a path without `..`",
        ),
        (
            "import \"missing\" as o;\no::x()",
            &format!("cannot import \"missing\": no file {}", dir.join("missing.rhai").display()),
        ),
        ("import \"notes.txt\" as o;\no::x()", "cannot import \"notes.txt\": only .rhai files can be imported"),
    ];
    for (i, (src, msg)) in cases.iter().enumerate() {
        let p = write(&dir, &format!("s{i}.rhai"), src);
        let e = load(&p).unwrap_err();
        assert_eq!((e.line, e.col, e.kind, e.message.as_str()), (1, 8, Import, *msg), "{src}");
        assert_eq!(e.file, p.display().to_string());
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(root.join("outside.rhai"), dir.join("link.rhai")).unwrap();
        let p = write(&dir, "sl.rhai", "import \"link\" as o;\no::x()");
        let e = load(&p).unwrap_err();
        assert_eq!(e.message, "cannot import \"link\": it leads outside the scene's folder");
    }
}

#[test]
fn a_long_chain_of_imports_shows_the_ends_of_its_trail() {
    // c0 imports c1, which imports c2, … c300: c44 would hold 257 modules
    let dir = folder("imports-chain");
    for i in 0..300 {
        write(&dir, &format!("lib/c{i}.rhai"), &format!("import \"c{}\" as a;\n", i + 1));
    }
    write(&dir, "lib/c300.rhai", "fn f() { 1 }\n");
    let p = write(&dir, "chain.rhai", "import \"lib/c0\" as m;\nsphere(1.0)");
    let e = load(&p).unwrap_err();
    assert!(e.message.contains("keep chains of imports short"), "{e}");
    assert_eq!(e.trail.len(), 45, "{e}");
    // the trail as shown: its eight innermost steps, how many more, its eight outermost
    let shown = e.to_string();
    let steps: Vec<&str> = shown.lines().filter(|l| l.starts_with(" = ")).collect();
    assert_eq!(steps.len(), 17, "{shown}");
    assert_eq!(steps[8], " = … 29 more", "{shown}");
    assert!(steps[16].contains("imported at") && steps[16].contains("chain.rhai:1:8"), "{shown}");
}

#[test]
fn imports_that_fan_out_are_refused_at_the_import_that_passes_the_limit() {
    // lib/f0 imports f1 under eight names, f1 imports f2 so, f2 imports f3: f2
    // holds 9 modules, f1 73, and f0 would hold 585 (Rhai indexes every path)
    let dir = folder("imports-fan");
    let names = |next: &str| (0..8).map(|i| format!("import \"{next}\" as m{i}; ")).collect::<String>();
    write(&dir, "lib/f3.rhai", "fn f() { 1 }\n");
    for (f, next) in [("f2", "f3"), ("f1", "f2"), ("f0", "f1")] {
        write(&dir, &format!("lib/{f}.rhai"), &format!("{}\nfn f() {{ 1 }}\n", names(next)));
    }
    let p = write(&dir, "fan.rhai", "import \"lib/f0\" as f;\nsphere(1.0)");
    let shown = |f: &str| dir.join(f).display().to_string();
    let started = std::time::Instant::now();
    let e = load(&p).unwrap_err();
    // (the fourth import of f1 takes f0 to 1 + 4 × 73 = 293 modules)
    let at = names("f1").match_indices("import").nth(3).unwrap().0 + 8;
    assert_eq!((e.file.as_str(), e.line, e.col, e.kind), (shown("lib/f0.rhai").as_str(), 1, at, Import), "{e}");
    assert!(e.message.starts_with("cannot import \"f1\": "), "{e}");
    assert!(e.message.contains("would hold more than 256 modules"), "{e}");
    assert!(started.elapsed() < std::time::Duration::from_secs(20), "{:?}", started.elapsed());
    // a diamond (two files importing a third) and one file imported under two
    // names by the scene are far below it
    write(&dir, "lib/c.rhai", "fn c() { 1.0 }\n");
    write(&dir, "lib/a.rhai", "import \"c\" as c;\nfn a() { c::c() }\n");
    write(&dir, "lib/b.rhai", "import \"c\" as c;\nfn b() { c::c() }\n");
    let p = write(
        &dir,
        "diamond.rhai",
        "import \"lib/a\" as a;\nimport \"lib/b\" as b;\nimport \"lib/b\" as b2;\nsphere(a::a() + b::b() + b2::b())",
    );
    load(&p).unwrap_or_else(|e| panic!("{e}"));
    // an import in a function counts once, however often the function runs
    write(&dir, "lib/lazy.rhai", "fn lazy() {\n    import \"c\" as c;\n    c::c()\n}\n");
    let p = write(
        &dir,
        "lazy.rhai",
        "import \"lib/lazy\" as l;\nlet r = 0.0;\nfor i in 0..300 { r += l::lazy(); }\nsphere(r / 300.0)",
    );
    load(&p).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn limits_reached_inside_functions_point_inside_them() {
    // Rhai moves these errors out to the outermost call; a second run under its
    // debugger finds the statement, and the calls that led there
    let called = |what: &str, file: &str, line: usize, col: usize, times: usize| sdfray_scene::Called {
        what: what.into(),
        import: false,
        file: file.into(),
        line,
        col,
        times,
    };
    let small = Limits { operations: 100_000, ..Limits::default() };
    let e = run(
        "fn spin(n) {\n    loop {\n        n += 1;\n    }\n}\nfn run() { spin(0) }\nrun();\nsphere(1)",
        small.clone(),
    );
    assert_eq!((e.line, e.col, e.kind), (3, 9, Limit(Some(L::Operations))), "{e}");
    assert_eq!(e.source_line.as_deref(), Some("        n += 1;"));
    assert!(e.message.starts_with("the script ran more than 100000 operations"), "{e}");
    assert_eq!(e.trail, [called("spin", "bad.rhai", 6, 12, 1), called("run", "bad.rhai", 7, 1, 1)]);
    assert_eq!(
        e.to_string().lines().skip(3).collect::<Vec<_>>(),
        [" = in `spin`, called at bad.rhai:6:12", " = in `run`, called at bad.rhai:7:1"]
    );

    // a recursion: its calls from one place are one step of the trail
    let e = run("fn f(x) {\n    let y = x + 1;\n    f(y)\n}\nfn g() { f(0) }\ng()", Limits::default());
    assert_eq!((e.line, e.col, e.kind), (3, 5, Limit(Some(L::CallLevels))), "{e}");
    assert_eq!(
        e.trail,
        [called("f", "bad.rhai", 3, 5, 62), called("f", "bad.rhai", 5, 10, 1), called("g", "bad.rhai", 6, 1, 1)]
    );
    assert!(e.to_string().contains(" = in `f`, called at bad.rhai:3:5 (62 nested calls)\n"), "{e}");

    // inside a closure that a native function calls (shown by its parameters)
    let e = run(
        "let a = [1, 2];\nlet b = a.map(|x| {\n    while x > 0 { x += 1; }\n    x\n});\nfn unused() { 1 }",
        small.clone(),
    );
    // (stopped in the loop's condition, which is a place of its own)
    assert_eq!((e.line, e.col), (3, 11), "{e}");
    assert_eq!(e.trail, [called("|x|", "bad.rhai", 2, 11, 1), called("map", "bad.rhai", 2, 11, 1)]);
    assert!(e.to_string().contains(" = in the closure `|x|`, called at bad.rhai:2:11\n"), "{e}");

    // a mutual recursion: each call of the cycle once, with how often it repeats
    let e = run("let x = f(0);\nfn f(n) { g(n + 1) }\nfn g(n) { f(n + 1) }", Limits::default());
    assert_eq!((e.line, e.col), (3, 11), "{e}");
    assert_eq!(
        e.trail,
        [called("g", "bad.rhai", 2, 11, 32), called("f", "bad.rhai", 3, 11, 31), called("f", "bad.rhai", 1, 9, 1)]
    );
    // a recursion that takes its two call sites in turns of two folds as one turn of four
    let e = run("fn f(n) {\n    if n % 4 < 2 { f(n + 1) }\n    else { f(n + 1) }\n}\nf(0)", Limits::default());
    assert!(e.trail.len() <= 5 && e.trail.iter().map(|c| c.times).sum::<usize>() == 64, "{e}");
    // and any error's trail folds so (not only a limit's)
    let e = run("fn f(n) { if n == 6 { sphere(-1.0) } else { f(n + 1) } }\nf(0)", Limits::default());
    assert_eq!(e.trail, [called("f", "bad.rhai", 1, 45, 6), called("f", "bad.rhai", 2, 1, 1)], "{e}");
    // stopped as a function was called, before its first statement: at that call
    // (not nowhere, and not at a statement an earlier call ran at that depth)
    let e =
        run("fn cond(x) { x > -1 }\nfn f() {\n    let x = 0;\n    while cond(x) { x += 1; }\n}\nf();", small.clone());
    assert_eq!((e.line, e.col), (4, 11), "{e}");
    assert_eq!(e.trail, [called("f", "bad.rhai", 6, 1, 1)]);
    let siblings = "fn g(x) {\n    x\n}\nfn k(x) { x }\nfn f() { loop { g(1) + k(1); } }\nf();";
    for ops in [1004, 1005, 1010, 1011] {
        let e = run(siblings, Limits { operations: ops, ..Limits::default() });
        assert_eq!(e.trail.last(), Some(&called("f", "bad.rhai", 6, 1, 1)), "{ops}: {e}");
        // (in g's body, or at the call of g or of k in f's, named by the trail)
        match e.trail[..] {
            [_] => assert!([(5, 10), (5, 17), (5, 24)].contains(&(e.line, e.col)), "{ops}: {e}"),
            _ => assert_eq!((e.line, e.col, e.trail[0].what.as_str()), (2, 5, "g"), "{ops}: {e}"),
        }
    }
    // a closure's captured variable is not a statement of its own
    let captured = "let base = 2;\nlet r = |n| { let k = 0; while true { k += base; } };\nr.call(0);";
    for ops in [100_000, 100_001, 100_002] {
        let e = run(captured, Limits { operations: ops, ..Limits::default() });
        assert_eq!((e.line, e.col), (2, 39), "{ops}: {e}");
        // (named by the parameter it declares, not with the variable it captured)
        assert!(e.to_string().contains(" = in the closure `|n|`, called at bad.rhai:3:3"), "{ops}: {e}");
    }
    // a closure in a map's property, called as its method
    let e = run("let m = #{ f: |x| {\n    loop { x += 1; }\n} };\nm.f(1);", small.clone());
    assert_eq!((e.line, e.col), (2, 12), "{e}");
    assert_eq!(e.trail, [called("|x|", "bad.rhai", 4, 3, 1)], "{e}");

    // in an imported file, called from the scene
    let dir = folder("limits-in-functions");
    write(
        &dir,
        "lib/parts.rhai",
        "fn spin(n) {\n    while n > 0 {\n        n += 1;\n    }\n    n\n}\nfn ring() { spin(1) }\n",
    );
    let p = write(
        &dir,
        "main.rhai",
        "import \"lib/parts\" as parts;\nfn build() {\n    parts::ring()\n}\nbuild();\nsphere(1)",
    );
    let shown = |f: &str| dir.join(f).display().to_string();
    let e = load_with(&p, &Options { limits: small.clone(), ..Options::default() }).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), (shown("lib/parts.rhai").as_str(), 2, 11), "{e}");
    assert_eq!(
        e.trail,
        [
            called("spin", &shown("lib/parts.rhai"), 7, 13, 1),
            called("ring", &shown("main.rhai"), 3, 12, 1),
            called("build", &shown("main.rhai"), 5, 1, 1)
        ]
    );

    // a closure in a library, placed there by its caller (`map`): the scene's call is the scene's
    write(&dir, "lib/each.rhai", "fn each(a) {\n    a.map(|x| { loop { x += 1; } })\n}\n");
    let p = write(&dir, "each.rhai", "import \"lib/each\" as m;\nlet r = m::each([1]);\nsphere(1)");
    let e = load_with(&p, &Options { limits: small.clone(), ..Options::default() }).unwrap_err();
    assert_eq!((e.file.as_str(), e.line), (shown("lib/each.rhai").as_str(), 2), "{e}");
    assert_eq!(e.trail.last(), Some(&called("each", &shown("each.rhai"), 2, 12, 1)), "{e}");

    // a recursion run as a file is imported: placed in it, the import after the calls
    write(&dir, "lib/top.rhai", "fn down(n) {\n    down(n + 1)\n}\nlet z = down(0);\n");
    let p = write(&dir, "deep.rhai", "import \"lib/top\" as t;\nsphere(1)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), (shown("lib/top.rhai").as_str(), 2, 5), "{e}");
    // (and names the limit: one stopped inside an import is still that limit)
    assert_eq!(e.kind, Limit(Some(L::CallLevels)), "{e}");
    assert!(e.message.ends_with("; raise the call_levels limit"), "{e}");
    let import = sdfray_scene::Called { import: true, ..called(&shown("lib/top.rhai"), &shown("deep.rhai"), 1, 8, 1) };
    assert_eq!(
        e.trail,
        [called("down", &shown("lib/top.rhai"), 2, 5, 63), called("down", &shown("lib/top.rhai"), 4, 9, 1), import]
    );

    // a loop at the top level is placed where it is, with no trail (no second run)
    let e = run("fn f() { 1 }\nlet n = 0;\nloop { n += f(); }", small.clone());
    assert_eq!((e.line, e.kind, e.trail.len()), (3, Limit(Some(L::Operations)), 0), "{e}");
    // a value grown too large is not looked for (the debugger would copy the
    // array at every push): the outermost call it is
    let e =
        run("fn fill() { let a = []; loop { a.push(1); } }\nfill()", Limits { array_size: 100, ..Limits::default() });
    assert_eq!((e.line, e.col, e.trail.len()), (2, 1, 0), "{e}");
}

#[test]
fn errors_in_imported_files_point_into_them() {
    let dir = folder("imports-errors");
    write(&dir, "lib/parts.rhai", "fn leg(h) {\n    capped_cylinder(h, -1.0)\n}\n");
    write(&dir, "lib/broken.rhai", "fn leg(h) {\n    capped_cylinder(h 0.1)\n}\n");
    // (an import is relative to the file that imports: lib/a's "b" is lib/b)
    write(&dir, "lib/a.rhai", "import \"b\" as b;\nfn f() { 1 }\n");
    write(&dir, "lib/b.rhai", "import \"a\" as a;\nfn g() { 1 }\n");
    let shown = |f: &str| dir.join(f).display().to_string();

    let p = write(&dir, "runtime.rhai", "import \"lib/parts\" as parts;\nparts::leg(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col, e.kind), (shown("lib/parts.rhai").as_str(), 2, 5, Value));
    assert_eq!(e.message, "capped_cylinder: r must be positive, got -1");
    assert_eq!(e.source_line.as_deref(), Some("    capped_cylinder(h, -1.0)"));
    assert!(e.files.iter().any(|f| f.ends_with("lib/parts.rhai")), "{:?}", e.files);
    // the call that led there: the scene file's, not only the module's line
    let called = |what: &str, import: bool, file: &str, line: usize, col: usize| sdfray_scene::Called {
        what: what.into(),
        import,
        file: shown(file),
        line,
        col,
        times: 1,
    };
    assert_eq!(e.trail, [called("leg", false, "runtime.rhai", 2, 8)]);
    assert!(e.to_string().ends_with(&format!("\n = in `leg`, called at {}:2:8", shown("runtime.rhai"))), "{e}");
    // through two functions, innermost first; and an error while importing
    write(&dir, "lib/rows.rhai", "import \"parts\" as p;\nfn row(n) {\n    p::leg(n)\n}\n");
    let p = write(&dir, "rows.rhai", "import \"lib/rows\" as rows;\n\nrows::row(2.0)");
    let e = load(&p).unwrap_err();
    assert_eq!(e.trail, [called("leg", false, "lib/rows.rhai", 3, 8), called("row", false, "rows.rhai", 3, 7)]);
    write(&dir, "lib/top.rhai", "let s = sphere(-1.0);\n");
    let p = write(&dir, "top.rhai", "import \"lib/top\" as t;\nsphere(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!(e.trail, [called(&shown("lib/top.rhai"), true, "top.rhai", 1, 8)]);
    // an error that is the call's own has no step inside it
    let p = write(&dir, "own.rhai", "import \"lib/parts\" as parts;\nparts::leg(1.0, 2.0)");
    assert_eq!(load(&p).unwrap_err().trail, []);

    // an error in a closure of the scene file, called by a module's function,
    // is in the scene file (Rhai names the caller's file)
    write(&dir, "lib/apply.rhai", "// a helper\n// that applies\nfn apply(f, s) { f.call(s) }\n");
    let p = write(
        &dir,
        "closure.rhai",
        "import \"lib/apply\" as a;\nlet f = |s| s.material(-4);\na::apply(f, sphere(1.0))",
    );
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), (shown("closure.rhai").as_str(), 2, 15), "{e}");
    assert_eq!(e.source_line.as_deref(), Some("let f = |s| s.material(-4);"));

    // a module's function called by its bare name, or its closure called from
    // the scene file, says so (Rhai finds no function: not a wrong count)
    let p = write(&dir, "bare.rhai", "import \"lib/parts\" as parts;\nleg(1.0)");
    let e = load(&p).unwrap_err();
    let lib = shown("lib/parts.rhai");
    assert_eq!(e.message, format!("unknown function `leg` (it is {lib}'s: call it as `parts::leg(..)`)"));
    write(&dir, "lib/maker.rhai", "fn maker() {\n    |s| s.translate(1.0, 0.0, 0.0)\n}\n");
    let p = write(&dir, "made.rhai", "import \"lib/maker\" as m;\nlet f = m::maker();\nf.call(sphere(1.0))");
    let e = load(&p).unwrap_err();
    assert_eq!((e.line, e.col), (3, 3));
    assert!(e.message.starts_with(&format!("this closure was made in {}, and", shown("lib/maker.rhai"))), "{e}");
    // (and a wrong count inside a module is still the module's own)
    write(&dir, "lib/self.rhai", "fn g(a) { a }\nfn f() { g(1.0, 2.0) }\n");
    let p = write(&dir, "selfcall.rhai", "import \"lib/self\" as s;\ns::f()");
    assert_eq!(load(&p).unwrap_err().message, "wrong number of arguments for `g`: got 2, expected g(a)");

    // a module's function misspelt, or called with the wrong count, is named with its module
    let p = write(&dir, "typo.rhai", "import \"lib/parts\" as parts;\nparts::lge(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.line, e.col, e.kind), (2, 8, Unknown), "{e}");
    assert_eq!(e.message, "unknown function `parts::lge` (did you mean `parts::leg`?)");
    let p = write(&dir, "count.rhai", "import \"lib/parts\" as parts;\nparts::leg()");
    let e = load(&p).unwrap_err();
    assert_eq!(e.message, "wrong number of arguments for `parts::leg`: got 0, expected parts::leg(h)");
    // a private function, or one only the scene has, is not the module's
    write(&dir, "lib/k.rhai", "private fn secret() { 1 }\nfn shown(x) { x }\n");
    let p = write(&dir, "private.rhai", "import \"lib/k\" as k;\nk::secret()");
    assert_eq!(load(&p).unwrap_err().message, "unknown function `k::secret` (`secret` is private to its file)");
    // a module's constant misspelt, not exported, or a function named without its call
    write(
        &dir,
        "lib/c.rhai",
        "export const MARBLE = 1.0;\nconst SECRET = 2.0;\nfn column(h) { let local = h; local }\nlet x = 3.0;\nexport x as GRANITE;\n",
    );
    let p = write(&dir, "constant.rhai", "import \"lib/c\" as c;\nsphere(c::MARBEL)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.line, e.col, e.kind), (2, 8, Unknown), "{e}");
    assert_eq!(e.message, "unknown variable `c::MARBEL` (did you mean `c::MARBLE`?)");
    let p = write(&dir, "unexported.rhai", "import \"lib/c\" as c;\nsphere(c::SECRET)");
    let lib = shown("lib/c.rhai");
    assert_eq!(
        load(&p).unwrap_err().message,
        format!(
            "unknown variable `c::SECRET` (`SECRET` is not exported: declare it `export const SECRET = ..;` in {lib})"
        )
    );
    let p = write(&dir, "uncalled.rhai", "import \"lib/c\" as c;\nsphere(c::column)");
    assert_eq!(
        load(&p).unwrap_err().message,
        "unknown variable `c::column` (`c::column` is a function: call it as `c::column(..)`)"
    );
    // (a function's local is no constant of the file; an alias is an export)
    let p = write(&dir, "local.rhai", "import \"lib/c\" as c;\nsphere(c::local)");
    assert_eq!(load(&p).unwrap_err().message, "unknown variable `c::local`");
    let p = write(&dir, "alias.rhai", "import \"lib/c\" as c;\nsphere(c::GRANIT)");
    assert_eq!(load(&p).unwrap_err().message, "unknown variable `c::GRANIT` (did you mean `c::GRANITE`?)");
    let p = write(&dir, "far.rhai", "import \"lib/c\" as c;\nsphere(c::BASALT + c::GRANITE)");
    assert_eq!(load(&p).unwrap_err().message, "unknown variable `c::BASALT`");
    let p = write(&dir, "local.rhai", "import \"lib/k\" as k;\nfn mine(x) { x }\nk::mine(1.0)");
    assert_eq!(load(&p).unwrap_err().message, "unknown function `k::mine`");
    // the module is the file its alias names, not any imported file
    write(&dir, "lib/a2.rhai", "fn size(x) { x }\n");
    write(&dir, "lib/b2.rhai", "fn sizes(x, y) { x }\n");
    let p = write(&dir, "two.rhai", "import \"lib/a2\" as a;\nimport \"lib/b2\" as b;\na::sizes(1.0)");
    assert_eq!(load(&p).unwrap_err().message, "unknown function `a::sizes` (did you mean `a::size`?)");
    let p = write(&dir, "two-b.rhai", "import \"lib/a2\" as a;\nimport \"lib/b2.rhai\" as b;\nb::sizes(1.0)");
    assert_eq!(
        load(&p).unwrap_err().message,
        "wrong number of arguments for `b::sizes`: got 1, expected b::sizes(x, y)"
    );
    // a module with no functions has none to offer; an import in a comment or a
    // backtick string is no import
    write(&dir, "lib/c2.rhai", "const K = 1;\n");
    let p = write(&dir, "none.rhai", "import \"lib/c2\" as c;\nimport \"lib/b2\" as b;\nc::sizes(1.0)");
    assert_eq!(load(&p).unwrap_err().message, "unknown function `c::sizes`");
    for decoy in ["// import \"lib/b2\" as a;", "/* import \"lib/b2\" as a; */", "let s = `import \"lib/b2\" as a`;"] {
        let src = format!("{decoy}\nimport \"lib/a2\" as a;\nimport \"lib/b2\" as b;\na::sizes(1.0)");
        let p = write(&dir, "decoy.rhai", &src);
        assert_eq!(load(&p).unwrap_err().message, "unknown function `a::sizes` (did you mean `a::size`?)", "{decoy}");
    }
    // a nested import written from the scene's folder says how imports resolve
    write(&dir, "lib/old.rhai", "import \"lib/parts\" as q;\nfn f() { 1 }\n");
    let p = write(&dir, "old.rhai", "import \"lib/old\" as o;\nsphere(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), (shown("lib/old.rhai").as_str(), 1, 8));
    let hint =
        format!("(imports are relative to the importing file, here {}: write the path from there)", shown("lib"));
    assert!(e.message.ends_with(&hint), "{}", e.message);

    let p = write(&dir, "syntax.rhai", "import \"lib/broken\" as parts;\nparts::leg(1.0)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col, e.kind), (shown("lib/broken.rhai").as_str(), 2, 23, Syntax));
    let import = sdfray_scene::Called {
        what: shown("lib/broken.rhai"),
        import: true,
        file: shown("syntax.rhai"),
        line: 1,
        col: 8,
        times: 1,
    };
    assert_eq!(e.trail, [import], "the import that led to the syntax error");
    assert_eq!(e.message, "expecting ',' to separate the arguments to function call 'capped_cylinder'");

    let p = write(&dir, "cycle.rhai", "import \"lib/a\" as a;\nsphere(1)");
    let e = load(&p).unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col, e.kind), (shown("lib/b.rhai").as_str(), 1, 8, Import));
    let circle = format!("{} → {} → {}", shown("lib/a.rhai"), shown("lib/b.rhai"), shown("lib/a.rhai"));
    assert_eq!(e.message, format!("cannot import \"a\": the imports go round in a circle ({circle})"));

    let p = write(&dir, "self.rhai", "import \"self\" as me;\nsphere(1)");
    let e = load(&p).unwrap_err();
    assert_eq!(e.message, "cannot import \"self\": it imports itself");
}

#[test]
fn a_missing_scene_file_is_a_diagnostic() {
    let e = load("no/such/scene.rhai").unwrap_err();
    assert_eq!(e.kind, Io);
    assert_eq!(e.to_string(), "no/such/scene.rhai: cannot read: no such file or directory");
}

#[test]
fn mutated_scripts_never_panic() {
    // every example, cut and corrupted in many places: diagnostics, never panics
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let junk = [
        "(", ")", "{", "}", ";", ",", ".", "-", "\"", "#{", "[", "]", "0", "1e99", "-1", "let", "fn", "x", "|", "&",
        "..", "::",
    ];
    let opts = Options { limits: Limits { operations: 200_000, ..Limits::default() }, ..Options::default() };
    let mut runs = 0;
    // (in name order: the one seeded stream then replays the same mutations anywhere)
    let mut paths: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    paths.sort();
    for path in paths {
        if path.extension().is_none_or(|e| e != "rhai") {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let chars: Vec<char> = src.chars().collect();
        for _ in 0..12 {
            let mut s: Vec<char> = chars.clone();
            for _ in 0..3 {
                let at = next(s.len().max(1));
                match next(3) {
                    0 => {
                        let end = (at + next(8)).min(s.len());
                        s.drain(at..end);
                    }
                    1 => s.splice(at..at, junk[next(junk.len())].chars()).for_each(drop),
                    _ => s.truncate(at),
                }
            }
            let text: String = s.into_iter().collect();
            let _ = load_with_text(&path, &text, &opts);
            runs += 1;
        }
    }
    assert!(runs > 100);
}

fn load_with_text(path: &Path, text: &str, opts: &Options) -> Result<(), SceneError> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mutants");
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    for lib in std::fs::read_dir(path.parent().unwrap().join("lib")).unwrap() {
        let lib = lib.unwrap().path();
        std::fs::copy(&lib, dir.join("lib").join(lib.file_name().unwrap())).unwrap();
    }
    let p = dir.join(path.file_name().unwrap());
    std::fs::write(&p, text).unwrap();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load_with(&p, opts).map(|_| ())));
    let r = r.unwrap_or_else(|_| panic!("panic on:\n{text}"));
    if let Err(e) = &r {
        assert!(!e.message.contains("internal error"), "{e}\non:\n{text}");
        assert!(!e.message.is_empty());
    }
    r
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_script() {
    let dir = folder("bom");
    let path = dir.join("bom.rhai");
    std::fs::write(&path, "\u{feff}let s = sphere(1.0);\ns.translate(0.0, \"a\", 0.0)").unwrap();
    // the script runs, and positions count from the first real character
    let e = load(&path).map(|_| ()).unwrap_err();
    assert_eq!((e.line, e.col, e.kind), (2, 3, Arguments), "{e:?}");
    std::fs::write(&path, "\u{feff}sphere(1.0)").unwrap();
    load(&path).unwrap();
}

/// A character that does not show (a no-break space pasted from a web page, a
/// zero-width space, a direction control) is named by its code point: quoted,
/// it read as `unexpected ' '` or as nothing at all.
#[test]
fn an_invisible_character_is_named_by_its_code_point() {
    for (c, name) in [
        ('\u{a0}', "U+00A0 (no-break space)"),
        ('\u{200b}', "U+200B (zero-width space)"),
        ('\u{202e}', "U+202E (direction control)"),
    ] {
        let e = load_str("s.rhai", &format!("sphere({c}1.0)"), &Options::default()).map(|_| ()).unwrap_err();
        assert_eq!((e.line, e.col), (1, 8), "{e:?}");
        assert!(e.message.starts_with(&format!("unexpected {name}, a character that does not show")), "{}", e.message);
    }
    // (a line separator is named too, and not echoed raw: it ends a terminal's line)
    let e = load_str("s.rhai", "sphere(\u{2028}1.0)", &Options::default()).map(|_| ()).unwrap_err();
    assert!(e.message.starts_with("unexpected U+2028 (line separator)"), "{}", e.message);
    assert!(!e.to_string().contains('\u{2028}'), "{e}");
    // (a visible one is quoted as before)
    let e = load_str("s.rhai", "sphere(\u{2192}1.0)", &Options::default()).map(|_| ()).unwrap_err();
    assert!(e.message.contains('\u{2192}'), "{}", e.message);
}

/// A lone carriage return ends a line, as an editor shows it: the engine
/// counted one in a comment as a line and one elsewhere as a space, so a
/// comment ending in `\r\r\n` (a doubled CRLF) moved every later error a
/// line down, onto an empty one.
#[test]
fn a_lone_carriage_return_ends_a_line_wherever_it_stands() {
    let dir = folder("lone-cr");
    let path = dir.join("cr.rhai");
    for (text, line) in [
        ("// c\r\r\nsphere(-1.0)\r\r\n", 3),
        ("// c\rsphere(-1.0)\n", 2),
        ("let a = 1;\rsphere(-1.0)\n", 2),
        ("let a = 1;\r\nsphere(-1.0)\r\n", 2),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = load(&path).map(|_| ()).unwrap_err();
        assert_eq!((e.line, e.col), (line, 1), "{text:?}: {e:?}");
        assert!(e.to_string().contains("sphere(-1.0)"), "{text:?}: the line shown is the error's: {e}");
    }
}

#[test]
fn whole_number_settings_say_what_is_wrong() {
    let e = load_str("s.rhai", "scene(sphere(1.0)).settings(#{ march: #{ max_steps: -1 } })", &Options::default())
        .map(|_| ())
        .unwrap_err();
    // (named as every value out of its range is, the range with it)
    assert!(e.message.ends_with("settings: max steps must be between 1 and 1000000, got -1"), "{}", e.message);
    let e = load_str("s.rhai", "scene(sphere(1.0)).settings(#{ reflections: -3 })", &Options::default())
        .map(|_| ())
        .unwrap_err();
    assert!(e.message.ends_with("settings: reflections must be at most 8, got -3"), "{}", e.message);
}

#[test]
fn sort_orders_every_sortable_kind_and_prints_speak_the_language() {
    let printed = Arc::new(std::sync::Mutex::new(Vec::new()));
    let sink = printed.clone();
    let opts = Options {
        on_print: Some(Arc::new(move |s: &str| sink.lock().unwrap().push(s.to_string()))),
        ..Options::default()
    };
    let src = r#"
        fn down(x, y) { y - x }
        // NaNs above every number; 21 elements (the standard sort's small-sort cut-off is 20)
        let a = [];
        for i in 0..21 { a.push(if i % 4 == 0 { 0.0 / 0.0 } else { (i * 7 % 11).to_float() }); }
        a.sort();
        print(a);
        let b = [3, 1, 2]; b.sort_desc(); print(b);
        let c = ["b", "c", "a"]; c.sort(); print(c);
        // a function that is no order at all still ends, with every element kept
        let d = []; for i in 0..40 { d.push(i); }
        d.sort(|x, y| if (x ^ y) % 3 == 0 { -1 } else { 1 });
        print(d.len); print(d.reduce(|s, x| s + x, 0));
        let e = [5, 3, 4, 1, 2]; e.sort(|x, y| x - y); print(e);
        // float and boolean answers, the older form that names the function,
        // stability, and an array left as it was when the function fails
        let f = [3.0, 1.0, 2.0]; f.sort(|x, y| x - y); print(f);
        let g = [3, 1, 2]; g.sort(|x, y| x > y); print(g);
        let h = [1, 3, 2]; h.sort("down"); print(h);
        let k = [[1, "a"], [0, "b"], [1, "c"], [0, "d"]]; k.sort(|x, y| x[0] - y[0]); print(k);
        let m = [3, 1, 2]; try { m.sort(|x, y| if x == 1 { throw "no" } else { x - y }) } catch {} print(m);
        let u = [(), ()]; u.sort(); print(u.len);
        let s = "ab"; s.pad(5, "xy"); print(s);
        print(look_at([0.0, 0.0, -1.0], [0.0, 0.0, 0.0]));
        print(sun([0.0, 1.0, 0.0]));
        print(`${perlin(1)}`);
        sphere(1.0)
    "#;
    load_str("s.rhai", src, &opts).unwrap();
    let p = printed.lock().unwrap();
    let mut nan_last = p[0].trim_matches(|c| c == '[' || c == ']').split(", ").map(str::to_string).collect::<Vec<_>>();
    assert_eq!(nan_last.len(), 21, "{}", p[0]);
    assert!(nan_last.split_off(15).iter().all(|x| x == "NaN"), "{}", p[0]);
    let nums: Vec<f32> = nan_last.iter().map(|x| x.parse().unwrap()).collect();
    assert!(nums.windows(2).all(|w| w[0] <= w[1]), "{}", p[0]);
    assert_eq!(p[1], "[3, 2, 1]");
    assert_eq!(p[2], r#"["a", "b", "c"]"#);
    assert_eq!((p[3].as_str(), p[4].as_str()), ("40", "780"));
    assert_eq!(p[5], "[1, 2, 3, 4, 5]");
    assert_eq!(p[6], "[1.0, 2.0, 3.0]");
    assert_eq!(p[7], "[3, 2, 1]");
    assert_eq!(p[8], "[3, 2, 1]");
    assert_eq!(p[9], r#"[[0, "b"], [0, "d"], [1, "a"], [1, "c"]]"#);
    assert_eq!(p[10], "[3, 1, 2]");
    assert_eq!(p[11], "2");
    assert_eq!(p[12], "abxyx");
    assert_eq!(p[13], "camera(eye vec3(0.0, 0.0, -1.0), target vec3(0.0, 0.0, 0.0), fov 40.0)");
    assert_eq!(
        p[14],
        "light(sun toward vec3(0.0, 1.0, 0.0), colour vec3(1.0, 1.0, 1.0), intensity 1.0, soft shadows k 16.0)"
    );
    assert_eq!(p[15], "noise");
}

#[test]
fn a_file_that_is_not_utf8_says_where_and_what_it_probably_is() {
    let dir = std::env::temp_dir().join(format!("sdfray-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let latin1 = dir.join("latin1.rhai");
    std::fs::write(&latin1, b"sphere(1.0)\n// caf\xe9\n").unwrap();
    let e = load(&latin1).unwrap_err();
    assert!(
        e.message.ends_with("cannot read: not UTF-8 text: the byte 0xe9 at line 2, column 7 (save it as UTF-8)"),
        "{e}"
    );
    let utf16 = dir.join("utf16.rhai");
    std::fs::write(&utf16, b"\xff\xfes\x00").unwrap();
    let e = load(&utf16).unwrap_err();
    assert!(e.message.ends_with("at line 1, column 1 (it is UTF-16: save it as UTF-8)"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn too_many_declarations_are_refused_before_parsing() {
    let mut src: String = (0..=sdfray_scene::MAX_DECLARATIONS).map(|i| format!("let v{i} = {i};\n")).collect();
    src.push_str("sphere(1.0)\n");
    let e = load_str("d.rhai", &src, &Options::default()).unwrap_err();
    assert_eq!((e.line, e.col, e.kind), (sdfray_scene::MAX_DECLARATIONS + 1, 5, Limit(None)));
    assert!(e.message.starts_with("a script may declare at most 16384 names"), "{}", e.message);
    // (words that only contain the keyword do not count, nor a name declared again)
    let fine: String =
        (0..sdfray_scene::MAX_DECLARATIONS + 10).map(|i| format!("// letter{i} constant{i}\n")).collect();
    assert!(load_str("w.rhai", &format!("{fine}sphere(1.0)"), &Options::default()).is_ok());
    let again = "let a = 1;\n".repeat(sdfray_scene::MAX_DECLARATIONS + 10) + "sphere(1.0)";
    assert!(load_str("a.rhai", &again, &Options::default()).is_ok());
}

#[test]
fn a_parse_that_outlasts_the_seconds_limit_is_given_up_on() {
    // 60 000 parameters: Rhai's parse takes about 14 s (quadratic in the names)
    // and counts no operations; the caller hears of the limit some 5 s past it
    let params: Vec<String> = (0..60_000).map(|i| format!("p{i}")).collect();
    let src = format!("fn f({}) {{ 1 }}\nsphere(1.0)", params.join(",\n"));
    let opts = Options { limits: Limits { seconds: 1, ..Limits::default() }, ..Options::default() };
    let t0 = std::time::Instant::now();
    let e = load_str("p.rhai", &src, &opts).unwrap_err();
    assert_eq!(
        (e.kind, e.message.as_str()),
        (Limit(Some(L::Seconds)), "the script ran longer than 1 second; raise the seconds limit")
    );
    // (a hang guard, not a speed claim: the parse alone would run past 10 s)
    assert!(t0.elapsed() < std::time::Duration::from_secs(10), "{:?}", t0.elapsed());
}

#[test]
fn a_limit_of_zero_through_the_api_is_told_as_the_one_it_is() {
    // (the interpreter reads 0 as no limit: the engine holds it as 1, and says so)
    let opts = Options { limits: Limits { operations: 0, ..Limits::default() }, ..Options::default() };
    let e = load_str("zero.rhai", "let x = 0;\nfor i in 0..10 { x += 1; }\nsphere(1.0)", &opts).unwrap_err();
    assert!(e.message.starts_with("the script ran more than 1 operation "), "{e}");
}
