//! [`Limits`]: the resource limits a scene script runs under, and the messages
//! that name them.
//!
//! Bad input is the normal case for a scene file, and a script is a program: it
//! can loop forever, recurse without end, or build a field with a billion nodes.
//! Each of those is stopped by one named limit, and every limit's message names
//! it (`raise the NAME limit`; the command line adds `with --limit NAME=N`).
//! The limits are counts first: Rhai's operation counter is deterministic, so a
//! script passes or fails alike on every machine, and the clock (`seconds`) is
//! only the backstop for single operations that walk a long value. Rejected: a
//! wall-clock timeout alone, which makes the same script pass or fail depending
//! on the machine.

use std::fmt;

/// The most `call_levels` and `expr_depth` may be raised to (measured: 2000 nested
/// calls overflow the main thread's 8 MiB stack).
pub const MAX_DEPTH_LIMIT: usize = 1000;

/// What a script's recursion may take of its stack, in KiB, with the depths
/// (below [`MAX_DEPTH_LIMIT`]) multiplied out: `call_levels × (16 + expr_depth)`.
/// Rhai recurses once per call and once per level of expression, and measured
/// 4.7 KiB a call plus 0.9 KiB a level in a function's body (a body nests up to
/// half of `expr_depth`); the budget takes 16 KiB a call and 1 KiB a level of
/// `expr_depth`, over twice that. At the defaults (64 and 128) it is 9 MiB.
pub const MAX_STACK_KIB: u64 = 256 << 10;

/// The stack budget's KiB a call, besides its body's levels ([`MAX_STACK_KIB`]).
pub const STACK_KIB_PER_CALL: u64 = 16;

/// The most stack reserved for walking nested values, in KiB (1 GiB: 260 000
/// levels). Building a value even a tenth that deep takes minutes, past the
/// `seconds` limit (each level is a copy of the value so far: 20 000 levels
/// took 25 s), so size limits raised for long flat arrays do not reserve more.
pub const MAX_VALUE_STACK_KIB: u64 = 1 << 20;

/// The resource limits of one script run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most Rhai operations (statements, expressions, calls) the script may run.
    pub operations: u64,
    /// Deepest nesting of function calls (recursion).
    pub call_levels: usize,
    /// Deepest nesting of expressions in the source (at the top level; functions get half).
    pub expr_depth: usize,
    /// Longest string, in bytes.
    pub string_size: usize,
    /// Most elements in one array, counting those of the arrays inside it
    /// (20 000 `[x, y]` points are 60 000: Rhai counts nested arrays).
    pub array_size: usize,
    /// Largest object map.
    pub map_size: usize,
    /// Most nodes any one shape may have.
    pub nodes: usize,
    /// Most memory the script may hold at once, in MiB (enforced only when the
    /// run has a [`crate::Options::memory`] probe, as the CLI's runs do).
    pub memory: usize,
    /// Longest the script may run, in seconds of the clock: operations are
    /// not all alike (one on a long array or string walks all of it), so a
    /// script within every other limit can still run for minutes. (0 is held
    /// as 1: the clock is read every 64 operations, so no script stops at once.)
    pub seconds: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            operations: 20_000_000,
            call_levels: 64,
            expr_depth: 128,
            string_size: 1 << 20,
            array_size: 50_000,
            map_size: 10_000,
            nodes: 200_000,
            memory: 1024,
            seconds: 30,
        }
    }
}

/// One limit: its name (for `--limit NAME=N`) and what it bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// [`Limits::operations`].
    Operations,
    /// [`Limits::call_levels`].
    CallLevels,
    /// [`Limits::expr_depth`].
    ExprDepth,
    /// [`Limits::string_size`].
    StringSize,
    /// [`Limits::array_size`].
    ArraySize,
    /// [`Limits::map_size`].
    MapSize,
    /// [`Limits::nodes`].
    Nodes,
    /// [`Limits::memory`].
    Memory,
    /// [`Limits::seconds`].
    Seconds,
}

impl Limit {
    /// Every limit, in documentation order.
    pub const ALL: [Limit; 9] = [
        Limit::Operations,
        Limit::CallLevels,
        Limit::ExprDepth,
        Limit::StringSize,
        Limit::ArraySize,
        Limit::MapSize,
        Limit::Nodes,
        Limit::Memory,
        Limit::Seconds,
    ];

    /// The name used by `--limit NAME=N`.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Operations => "operations",
            Limit::CallLevels => "call_levels",
            Limit::ExprDepth => "expr_depth",
            Limit::StringSize => "string_size",
            Limit::ArraySize => "array_size",
            Limit::MapSize => "map_size",
            Limit::Nodes => "nodes",
            Limit::Memory => "memory",
            Limit::Seconds => "seconds",
        }
    }

    /// How the message of a limit that can be raised ends: `raise the NAME
    /// limit` (the command line adds how: `with --limit NAME=N`).
    pub fn raise(self) -> String {
        format!("raise the {} limit", self.name())
    }

    /// What the limit bounds, for the docs.
    pub fn about(self) -> &'static str {
        match self {
            Limit::Operations => "operations the script may run (stops endless loops)",
            Limit::CallLevels => "nested function calls (stops endless recursion); at most 1000",
            Limit::ExprDepth => {
                "levels of nested expressions in the source (a pair of brackets is two, each operator of a chain `a | b | c` one more); at most 1000, a function's body half of it"
            }
            Limit::StringSize => {
                "bytes of text in one value: a string, or all the strings of one array or map together"
            }
            Limit::ArraySize => {
                "elements in one array, counting those of arrays inside it (20000 `[x, y]` points are 60000)"
            }
            Limit::MapSize => {
                "entries in one object map (checked when the map is next passed to a built-in function or method, such as `m.len()` or `.material(m)`, not at `m[key] = v` itself nor when it is passed to a script's own function: Rhai skips those checks; the `memory` limit bounds it meanwhile)"
            }
            Limit::Nodes => {
                "nodes in one shape, a part counted once per use and a repeated one once per copy it evaluates (stops absurd scenes)"
            }
            Limit::Memory => "MiB of memory the script holds at once (the other size limits bound one value each)",
            Limit::Seconds => {
                "seconds the script may run by the clock (an operation on a long array or string walks all of it, so `operations` alone does not bound the time); a script still being parsed 5 seconds past it is given up on"
            }
        }
    }

    /// Parse a limit's name.
    pub fn parse(name: &str) -> Option<Limit> {
        Limit::ALL.into_iter().find(|l| l.name() == name)
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Limits {
    /// The value of one limit.
    pub fn get(&self, l: Limit) -> u64 {
        match l {
            Limit::Operations => self.operations,
            Limit::CallLevels => self.call_levels as u64,
            Limit::ExprDepth => self.expr_depth as u64,
            Limit::StringSize => self.string_size as u64,
            Limit::ArraySize => self.array_size as u64,
            Limit::MapSize => self.map_size as u64,
            Limit::Nodes => self.nodes as u64,
            Limit::Memory => self.memory as u64,
            Limit::Seconds => self.seconds,
        }
    }

    /// Apply one `NAME=N` setting (as given to `--limit`).
    ///
    /// ```
    /// let mut l = sdfray_scene::Limits::default();
    /// l.apply("operations=1_000_000").unwrap();
    /// assert_eq!(l.operations, 1_000_000);
    /// assert!(l.apply("speed=3").is_err());
    /// ```
    pub fn apply(&mut self, setting: &str) -> Result<(), String> {
        let names: Vec<&str> = Limit::ALL.iter().map(|l| l.name()).collect();
        let (name, value) = setting
            .split_once('=')
            .ok_or_else(|| format!("--limit needs NAME=N, got {setting:?} (limits: {})", names.join(", ")))?;
        let name = name.trim();
        let limit = Limit::parse(name).ok_or_else(|| {
            let hint = crate::error::suggest(name, names.iter().copied());
            format!("unknown limit `{name}`{hint} (limits: {})", names.join(", "))
        })?;
        let digits = value.trim().replace('_', "");
        let v: u64 = match digits.parse::<u64>() {
            Ok(v) if v > 0 => v,
            // (all digits, only too many of them)
            Err(_) if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) => {
                return Err(format!("--limit {name} can be at most {}, got {value:?}", u64::MAX));
            }
            _ => return Err(format!("--limit {name} needs a positive whole number, got {value:?}")),
        };
        // the engine stores most limits as usize and panics on nothing, but keep them sane
        let v_usize = usize::try_from(v).unwrap_or(usize::MAX);
        match limit {
            Limit::Operations => self.operations = v,
            // deeper than about a thousand, Rhai's recursion outgrows the stack
            Limit::CallLevels | Limit::ExprDepth if v_usize > MAX_DEPTH_LIMIT => {
                return Err(format!(
                    "--limit {name} can be at most {MAX_DEPTH_LIMIT} (deeper nesting overflows the stack), got {v}"
                ));
            }
            Limit::CallLevels => self.call_levels = v_usize,
            Limit::ExprDepth => self.expr_depth = v_usize,
            Limit::StringSize => self.string_size = v_usize,
            Limit::ArraySize => self.array_size = v_usize,
            Limit::MapSize => self.map_size = v_usize,
            Limit::Nodes => self.nodes = v_usize,
            Limit::Memory => self.memory = v_usize,
            Limit::Seconds => self.seconds = v,
        }
        Ok(())
    }

    /// The depths as the engine takes them (held to [`MAX_DEPTH_LIMIT`]).
    pub(crate) fn depths(&self) -> (usize, usize) {
        (self.call_levels.clamp(1, MAX_DEPTH_LIMIT), self.expr_depth.clamp(2, MAX_DEPTH_LIMIT))
    }

    /// The stack, in KiB, that recursion to the depth limits may take
    /// ([`MAX_STACK_KIB`] tells how it is counted).
    pub fn stack_kib(&self) -> u64 {
        let (calls, depth) = self.depths();
        calls as u64 * (STACK_KIB_PER_CALL + depth as u64)
    }

    /// The stack, in KiB, that walking the most deeply nested value the size
    /// limits allow may take: Rhai compares, prints and drops nested arrays and
    /// maps recursively, about 1.8 KiB a level (measured), and a value nests at
    /// most as deep as it has elements (`array_size` and `map_size` count those
    /// inside); 4 KiB a level, over twice that, up to [`MAX_VALUE_STACK_KIB`].
    pub fn value_stack_kib(&self) -> u64 {
        (self.array_size as u64).saturating_add(self.map_size as u64).saturating_mul(4).min(MAX_VALUE_STACK_KIB)
    }

    /// Whether the two depth limits together fit the stack a script may grow: a
    /// deep recursion through deeply nested expressions would overflow it,
    /// which aborts the process.
    pub fn check_depths(&self) -> Result<(), String> {
        if self.stack_kib() <= MAX_STACK_KIB {
            return Ok(());
        }
        let (calls, depth) = self.depths();
        let depth_for = (MAX_STACK_KIB / calls as u64).saturating_sub(STACK_KIB_PER_CALL);
        let calls_for = MAX_STACK_KIB / (STACK_KIB_PER_CALL + depth as u64);
        Err(format!(
            "call_levels {calls} with expr_depth {depth} could nest deeper than a script's stack may grow: call_levels × ({STACK_KIB_PER_CALL} + expr_depth) must be at most {MAX_STACK_KIB} (with call_levels {calls}, expr_depth up to {depth_for}; with expr_depth {depth}, call_levels up to {calls_for})"
        ))
    }

    /// Apply many `NAME=N` settings, and check the depths they leave together
    /// ([`Limits::check_depths`]: refused at once, not at every script).
    pub fn apply_all<S: AsRef<str>>(&mut self, settings: &[S]) -> Result<(), String> {
        settings.iter().try_for_each(|s| self.apply(s.as_ref()))?;
        self.check_depths()
    }

    /// The message for a script that ran into limit `l`.
    pub fn exceeded(&self, l: Limit) -> String {
        // (the engine holds the depths to the most a script may nest, and a size or
        // count of 0 as 1: Rhai reads 0 as no limit; and seconds too, see `Limits::seconds`)
        let n = match l {
            Limit::CallLevels | Limit::ExprDepth => self.get(l).min(MAX_DEPTH_LIMIT as u64),
            Limit::Operations | Limit::StringSize | Limit::ArraySize | Limit::MapSize | Limit::Seconds => {
                self.get(l).max(1)
            }
            _ => self.get(l),
        };
        // (`1 node`, `2 nodes`)
        let count = |n: u64, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let what = match l {
            Limit::Operations => {
                format!("the script ran more than {} (an endless loop?)", count(n, "operation", "operations"))
            }
            Limit::CallLevels => {
                format!("functions nest deeper than {} (endless recursion?)", count(n, "call", "calls"))
            }
            Limit::ExprDepth => format!(
                "an expression is nested deeper than {} ({} in a function's body; each operator of a chain such as `a | b | c` nests one more: join many parts with union_all([..]))",
                count(n, "level", "levels"),
                (n / 2).max(1)
            ),
            Limit::StringSize => format!(
                "text grew past {} in one value (a string, or the strings of one array or map together)",
                count(n, "byte", "bytes")
            ),
            Limit::ArraySize => format!(
                "an array grew longer than {} (counting those of the arrays inside it)",
                count(n, "element", "elements")
            ),
            Limit::MapSize => format!("an object map grew larger than {}", count(n, "entry", "entries")),
            Limit::Nodes => format!("a shape has more than {}", count(n, "node", "nodes")),
            Limit::Memory => format!("the script holds more than {n} MiB of memory"),
            Limit::Seconds => format!("the script ran longer than {}", count(n, "second", "seconds")),
        };
        let at_most = matches!(l, Limit::CallLevels | Limit::ExprDepth) && n >= MAX_DEPTH_LIMIT as u64;
        if at_most { format!("{what}, the most a script may nest") } else { format!("{what}; {}", l.raise()) }
    }
}
