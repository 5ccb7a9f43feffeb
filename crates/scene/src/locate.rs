//! Where a script stopped at a limit inside a function. Rhai passes a limit's
//! error (too many operations, calls nested too deep, a value grown too large:
//! its "system exceptions") straight out of every script function, setting its
//! position to each call on the way out, so the error names the outermost call
//! and the place inside is lost. A run is deterministic (no clock, no
//! randomness, the same operation count), so a run that stopped so is run once
//! more under Rhai's debugger, which keeps the stack of calls and reports each
//! statement before it runs: the statement running at each depth, and the stack
//! when the error leaves the innermost function, give the place where the
//! script stopped and the calls that led there. This is done for endless loops
//! and recursions (the operations and call-depth limits), not for a value grown
//! too large or the memory limit (see [`moved`]).
//!
//! Rejected: running every script under the debugger (it copies each call's
//! arguments into its stack, a cost to every run for the few that fail), and
//! naming each statement's line as it runs in the progress callback (Rhai gives
//! that callback no position).

use crate::error::{Frame, SceneError};
use crate::state::{ScriptFn, lock};
use rhai::debugger::{DebuggerCommand, DebuggerEvent};
use rhai::{AST, ASTNode, Dynamic, Engine, EvalAltResult, ImmutableString, Position};
use std::collections::HashSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Whether `e` is a limit's error that Rhai may have moved out of the function
/// it happened in, and that a second run reaches the same way (the clock's
/// limit and a cancel are not: they depend on when), and cheaply: not a value
/// grown too large or the memory limit, since the debugger copies every
/// call's arguments (each `a.push(x)` copies `a`: a run that fills a big
/// array would take time quadratic in its size).
pub(crate) fn moved(e: &EvalAltResult) -> bool {
    use EvalAltResult as E;
    match limit(e) {
        E::ErrorTooManyOperations(_) | E::ErrorStackOverflow(_) | E::ErrorTooManyVariables(_) => true,
        E::ErrorTerminated(why, _) => why.clone().into_string().is_ok_and(|w| w == crate::engine::STOP_OPERATIONS),
        _ => false,
    }
}

/// Whether `e` is placed where Rhai places a limit's error that left a
/// function: at a call (a name and its `(`) of one of the script's functions
/// (`fns`), of a function that calls the closures it is given, or of a name no
/// native function has (`native` says which do): a closure in a map's
/// property (`m.f(1)`). One placed elsewhere happened
/// there, and one at another call (`sphere(` in a loop at the top level)
/// needs no second run.
pub(crate) fn at_call(e: &SceneError, fns: &[ScriptFn], native: impl Fn(&str) -> bool) -> bool {
    let Some(rest) = e.source_line.as_deref().and_then(|line| crate::site::from_col(line, e.col)) else { return false };
    // (`parts::ring(`: the name after the module's)
    let called = rest.trim_start_matches(|c: char| c.is_alphanumeric() || c == '_' || c == ':');
    let name = rest[..rest.len() - called.len()].rsplit("::").next().unwrap_or("");
    let Some(args) = called.trim_start().strip_prefix('(') else { return false };
    // (a closure caller given only literals, `a.index_of(2)` or `a.sort()`,
    // calls none; `f.call(2)` calls what it is called on)
    let may_call = || {
        let args = args.trim_start();
        name == "call"
            || !args.starts_with(')')
                && (args.contains('|') || args.starts_with(|c: char| c.is_alphabetic() || c == '_'))
    };
    let closure = || !KEYWORD_FNS.contains(&name) && !native(name);
    !name.is_empty()
        && (fns.iter().any(|f| f.name == name) || (CLOSURE_CALLERS.contains(&name) && may_call()) || closure())
}

/// The functions Rhai's language itself gives, which no package registers.
const KEYWORD_FNS: [&str; 9] = ["Fn", "call", "curry", "type_of", "print", "debug", "eval", "is_def_var", "is_def_fn"];

/// Whether `engine` has a native function (its own or a package's) named `name`.
pub(crate) fn native(engine: &Engine, name: &str) -> bool {
    !engine.collect_fn_metadata(None, |f| (f.metadata.name == name).then_some(()), true).is_empty()
}

/// Rhai's functions that call a closure they are given (and `call`, which
/// calls a function pointer).
const CLOSURE_CALLERS: [&str; 16] = [
    "call",
    "map",
    "filter",
    "reduce",
    "reduce_rev",
    "for_each",
    "all",
    "some",
    "find",
    "find_map",
    "index_of",
    "retain",
    "drain",
    "dedup",
    "sort",
    "sort_by",
];

/// Whether the first run's error came through an import made inside a
/// function (a call outside the import in its trail): the calls of a second
/// run would not say where the import stands among them.
pub(crate) fn import_in_call(e: &SceneError) -> bool {
    e.trail.iter().skip_while(|c| !c.import).any(|c| !c.import)
}

/// The whole seconds a second run may take after a first that took `took`
/// under a limit of `seconds`: three times the first and one second (the
/// debugger makes a run about 2.5 times slower), within what is left of the
/// grace its caller waits past the limit for both
/// ([`PARSE_GRACE_SECONDS`](crate::PARSE_GRACE_SECONDS)) and within
/// [`MAX_RERUN_SECONDS`]; `None` when that leaves too little for a second run
/// to get as far.
pub(crate) fn budget(took: Duration, seconds: u64) -> Option<u64> {
    let took = took.as_secs_f64();
    let left = seconds.saturating_add(crate::PARSE_GRACE_SECONDS - 1).saturating_sub(took.ceil() as u64);
    let most = left.min(MAX_RERUN_SECONDS);
    ((took * 2.5).ceil() as u64 <= most).then(|| ((took * 3.0 + 1.0).ceil() as u64).min(most)).filter(|s| *s > 0)
}

/// The longest a second run may take: an error that took more than 4 s to
/// come is not held back longer to be placed (and the debugger copies every
/// call's arguments, so a loop that passes a big array around runs far slower
/// than 2.5 times).
const MAX_RERUN_SECONDS: u64 = 10;

/// The error a limit raised, inside the calls of native functions that wrap it
/// (`map` wraps what the closure it calls raises) and the imports it happened in.
pub(crate) fn limit(e: &EvalAltResult) -> &EvalAltResult {
    match e {
        EvalAltResult::ErrorInFunctionCall(_, _, inner, _) | EvalAltResult::ErrorInModule(_, inner, _) => limit(inner),
        e => e,
    }
}

/// Whether two runs stopped at the same limit.
pub(crate) fn same(a: &EvalAltResult, b: &EvalAltResult) -> bool {
    let (a, b) = (limit(a), limit(b));
    let token = |e: &EvalAltResult| match e {
        EvalAltResult::ErrorTerminated(why, _) => why.clone().into_string().ok(),
        _ => None,
    };
    std::mem::discriminant(a) == std::mem::discriminant(b) && token(a) == token(b)
}

/// A position as a key: (line, column), 0 where none.
fn key(p: Position) -> (usize, usize) {
    (p.line().unwrap_or(0), p.position().unwrap_or(0))
}

/// What the debugger saw of a run.
#[derive(Default)]
pub(crate) struct Trace {
    /// The positions where statements start, as the debugger reports them
    /// (an expression statement by its expression's position), in every file
    /// compiled so far; (line, column). (Not by file: Rhai names the caller's
    /// file inside a function of another; two files' statements at one place
    /// only move a caret to the start of an expression there.)
    statements: HashSet<(usize, usize)>,
    /// The statement running at each depth of calls (0: the top level).
    running: Vec<Running>,
    /// Where the run stopped, once a limit's error left a function.
    pub stopped: Option<Stopped>,
}

/// The statement running at one depth of calls.
#[derive(Clone)]
struct Running {
    /// The file Rhai names, and where the statement starts.
    at: (Option<ImmutableString>, Position),
    /// The call it runs in (its function and where that was called; `None` at
    /// the top level): a statement of an earlier call at the same depth is not
    /// this call's.
    call: Option<(ImmutableString, Position)>,
}

/// Where a run stopped at a limit inside a function.
pub(crate) struct Stopped {
    /// The calls that led there, outermost first.
    pub frames: Vec<Frame>,
    /// The file Rhai names for the statement that was running, and where it
    /// starts (or, when the innermost call had run none yet, that call).
    pub at: (Option<ImmutableString>, Position),
}

impl Trace {
    /// Adds the statements of `ast` (its functions' bodies included).
    pub(crate) fn add(&mut self, ast: &AST) {
        ast.walk(&mut |path: &[ASTNode]| {
            match path.last() {
                Some(ASTNode::Stmt(rhai::Stmt::Expr(e))) => {
                    self.statements.insert(key(e.position()));
                }
                // (not the variables a closure captures, which Rhai shares by a
                // statement at their first use in its body, nor empty ones)
                Some(ASTNode::Stmt(rhai::Stmt::Share(..) | rhai::Stmt::Noop(..))) => {}
                Some(ASTNode::Stmt(s)) => {
                    self.statements.insert(key(s.position()));
                    // a condition runs on its own, between turns of a loop's body
                    match s {
                        rhai::Stmt::While(f, _) | rhai::Stmt::Do(f, ..) | rhai::Stmt::If(f, _) => {
                            self.statements.insert(key(f.expr.position()));
                        }
                        rhai::Stmt::Switch(x, _) => {
                            self.statements.insert(key(x.0.position()));
                        }
                        _ => {}
                    }
                }
                _ => {}
            }
            true
        });
    }
}

/// Runs `ast` on `engine` with the debugger watching, into `trace`.
pub(crate) fn run_traced(
    mut engine: Engine,
    ast: &AST,
    trace: Arc<Mutex<Trace>>,
) -> Result<Dynamic, Box<EvalAltResult>> {
    lock(&trace).add(ast);
    #[allow(deprecated)] // (volatile, not deprecated: Rhai's marking)
    engine.register_debugger(
        |_, d| d,
        move |ctx, event, node, _, pos| {
            let stack = ctx.debugger().map(|d| d.call_stack()).unwrap_or(&[]);
            let depth = stack.len();
            let mut t = lock(&trace);
            let call = |f: &rhai::debugger::CallStackFrame| (f.fn_name.clone(), f.pos);
            match event {
                // a function's body begins (Rhai's empty statement at its start):
                // what ran at this depth before belongs to an earlier call
                DebuggerEvent::Step if matches!(node, ASTNode::Stmt(rhai::Stmt::Noop(_))) => {
                    t.running.truncate(depth);
                }
                // note the statement about to run at this depth (the deeper ones are done)
                DebuggerEvent::Start | DebuggerEvent::Step if t.statements.contains(&key(pos)) => {
                    let start = match node {
                        ASTNode::Stmt(s) => crate::statement_start(s),
                        ASTNode::Expr(e) => crate::expr_start(e),
                        _ => pos,
                    };
                    t.running.truncate(depth);
                    t.running.resize(depth, Running { at: (None, Position::NONE), call: None });
                    // (the file as Rhai holds it: a shared string, not a copy per statement)
                    let at = (ctx.global_runtime_state().source.clone(), start);
                    t.running.push(Running { at, call: stack.last().map(call) });
                }
                // the innermost function a limit's error leaves: the stack as it
                // is, and the statement that was running in it; or, where it had
                // run none yet (the limit came as it was called), its call
                DebuggerEvent::FunctionExitWithError(e) if t.stopped.is_none() && e.is_system_exception() => {
                    let mut frames: Vec<Frame> = stack
                        .iter()
                        .map(|f| Frame {
                            name: f.fn_name.to_string(),
                            source: f.source.as_ref().map(|s| s.to_string()),
                            pos: f.pos,
                        })
                        .collect();
                    let running = t.running.get(depth).filter(|r| r.call == stack.last().map(call));
                    let at = match running {
                        Some(r) => r.at.clone(),
                        // (its file is the caller's, which Rhai does not name here:
                        // the frame's is the callee's; see `ErrCtx::stopped`)
                        None => (None, frames.pop().map_or(Position::NONE, |last| last.pos)),
                    };
                    t.stopped = Some(Stopped { frames, at });
                }
                _ => {}
            }
            Ok(DebuggerCommand::StepInto)
        },
    );
    engine.eval_ast::<Dynamic>(ast)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Called, ErrorKind};

    fn placed(line: &str, col: usize) -> SceneError {
        SceneError {
            line: 1,
            col,
            source_line: Some(line.into()),
            ..SceneError::new("a.rhai", ErrorKind::Limit(None), "")
        }
    }

    #[test]
    fn a_second_run_is_for_errors_at_calls_that_can_hide_a_loop() {
        let f = ScriptFn {
            name: "ring".into(),
            params: vec![],
            captured: 0,
            imported: false,
            file: "a.rhai".into(),
            public: true,
        };
        let fns = [f];
        let at_call = |e: &SceneError, fns: &[ScriptFn]| {
            at_call(e, fns, |n| ["sphere", "len"].contains(&n) || CLOSURE_CALLERS.contains(&n))
        };
        // the script's functions (by a module's name too) and those that call closures
        assert!(at_call(&placed("let r = ring();", 9), &fns));
        assert!(at_call(&placed("let r = parts::ring ( 1 );", 9), &fns));
        assert!(at_call(&placed("a.map(|x| x)", 3), &fns));
        assert!(at_call(&placed("a.sort(by_size)", 3), &fns));
        assert!(at_call(&placed("r.call(0)", 3), &fns));
        // a closure in a map's property
        assert!(at_call(&placed("let r = m.f(1);", 11), &fns));
        // not one that is given no function
        assert!(!at_call(&placed("s += a.index_of(2);", 8), &fns));
        assert!(!at_call(&placed("a.sort();", 3), &fns));
        // nor a native function, or one of the language's own
        assert!(!at_call(&placed("n += a.len();", 8), &fns));
        assert!(!at_call(&placed("print(x)", 1), &fns));
        // not another call, not a place that is no call, not past the line
        assert!(!at_call(&placed("loop { s = s | sphere(1.0); }", 16), &fns));
        assert!(!at_call(&placed("loop { n += 1; }", 8), &fns));
        assert!(!at_call(&placed("ring", 1), &fns));
        assert!(!at_call(&placed("ring()", 40), &fns));
    }

    #[test]
    fn an_import_inside_a_call_is_not_run_again() {
        let step = |import| Called { what: "x".into(), import, file: "a.rhai".into(), line: 1, col: 1, times: 1 };
        let with = |trail: Vec<Called>| SceneError { trail, ..SceneError::new("a.rhai", ErrorKind::Limit(None), "") };
        assert!(!import_in_call(&with(vec![step(false), step(true), step(true)])));
        assert!(import_in_call(&with(vec![step(true), step(false)])));
        assert!(!import_in_call(&with(vec![])));
    }

    #[test]
    fn a_second_run_gets_what_it_needs_or_none() {
        let s = Duration::from_secs_f64;
        // three times the first and a second, in whole seconds
        assert_eq!(budget(s(0.2), 30), Some(2));
        assert_eq!(budget(s(1.0), 30), Some(4));
        // within the grace past the limit, and within the most
        assert_eq!(budget(s(1.2), 1), Some(3));
        assert_eq!(budget(s(3.5), 30), Some(10));
        // not where 2.5 times the first would not fit
        assert_eq!(budget(s(4.5), 30), None);
        assert_eq!(budget(s(5.0), 8), None);
    }
}
