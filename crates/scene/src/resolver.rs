//! The module resolver: `import "parts.rhai" as parts;` loads a `.rhai` file from
//! the scene's folder (or a folder below it), and from nowhere else.
//!
//! Paths are relative to the importing file (the scene, or an imported file in
//! a folder below it, so a library folder imports its own parts wherever it is
//! used), may not climb (`..`), must end in `.rhai` (or have no extension, which
//! means `.rhai`), and must still lie inside the scene's folder after links are
//! resolved. Each file is evaluated once per load (a cache by canonical
//! path), runs under the same operation counter as the scene, and a file that
//! imports itself, directly or not, is an error, and so is an import that
//! takes a file past [`MAX_HELD_MODULES`] (Rhai's module index copies every
//! path through the imports). Rejected: Rhai's
//! `FileModuleResolver`, which resolves absolute paths and `..` anywhere on disk.

use crate::error::{ErrorKind, fault};
use crate::state::{Folder, State, lock};
use rhai::module_resolvers::ModuleResolver;
use rhai::{Engine, EvalAltResult, GlobalRuntimeState, Module, Position, Scope};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

type SharedModule = Arc<Module>;
type RhaiResultOf<T> = Result<T, Box<EvalAltResult>>;

/// Resolves imports inside the scene's folder.
pub(crate) struct Resolver {
    pub state: Arc<State>,
}

/// Why an import cannot be loaded, and, for a file that does not exist (yet),
/// where it would be: `render --watch` watches for it.
struct Refused(String, Option<PathBuf>);

impl From<String> for Refused {
    fn from(m: String) -> Refused {
        Refused(m, None)
    }
}

/// The canonical path of an import and how to show it. `from` is the folder of
/// the importing file, relative to the scene's folder.
fn confine(folder: &Folder, from: &Path, name: &str) -> Result<(PathBuf, String), Refused> {
    let rel = Path::new(name);
    if name.trim().is_empty() {
        return Err("import needs a file name, like import \"parts.rhai\" as parts".to_string().into());
    }
    if rel.is_absolute() || rel.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir)) {
        return Err(format!("cannot import \"{name}\": only files in the scene's folder and the folders below it can be imported, by a path without `..`").into());
    }
    let mut rel = rel.to_path_buf();
    match rel.extension() {
        None => {
            rel.set_extension("rhai");
        }
        Some(e) if e == "rhai" => {}
        Some(_) => return Err(format!("cannot import \"{name}\": only .rhai files can be imported").into()),
    }
    let shown = folder.shown.join(from).join(&rel).display().to_string();
    let wanted = folder.canonical.join(from).join(&rel);
    let canon = wanted
        .canonicalize()
        .map_err(|_| Refused(format!("cannot import \"{name}\": no file {shown}"), Some(wanted.clone())))?;
    if !canon.starts_with(&folder.canonical) {
        return Err(format!("cannot import \"{name}\": it leads outside the scene's folder").into());
    }
    if !canon.is_file() {
        return Err(format!("cannot import \"{name}\": {shown} is not a file").into());
    }
    Ok((canon, shown))
}

/// The most modules one file may hold through its imports, counting every
/// import of every file it imports in turn. Rhai keeps an imported file's own
/// imports inside its module and indexes every path through them when the file
/// has run, with no limit checked: files that import the next one under 32
/// names, five deep, held 32⁴ copies and took 3.3 GB and 35 s before the
/// seconds limit could stop them. Real libraries hold a few dozen.
pub(crate) const MAX_HELD_MODULES: u64 = 256;

/// Count a module holding `held` modules against the file importing it now (the
/// innermost file being run), refusing the import that takes it past
/// [`MAX_HELD_MODULES`].
fn hold(st: &State, held: u64, statement: (Option<&str>, Position), name: &str) -> RhaiResultOf<()> {
    let pos = statement.1;
    let mut stack = lock(&st.import_stack);
    let Some((_, importer, total)) = stack.last_mut() else { return Ok(()) };
    // (an import statement counts once: one in a function runs at every call,
    // and holds its module only until the function returns)
    let key = (statement.0.unwrap_or_default().to_string(), pos.line(), pos.position());
    if lock(&st.held_by).contains(&key) {
        return Ok(());
    }
    let now = total.saturating_add(held);
    if now <= MAX_HELD_MODULES {
        *total = now;
        lock(&st.held_by).insert(key);
        return Ok(());
    }
    let msg = format!(
        "cannot import \"{name}\": {importer} would hold more than {MAX_HELD_MODULES} modules through its imports and theirs (each import of a file holds a copy of it and of everything it imports, and a chain of imports all it passes through): import each file once, under one name, and keep chains of imports short"
    );
    Err(fault(ErrorKind::Import, msg, pos))
}

impl Resolver {
    fn load(
        &self,
        engine: &Engine,
        global: Option<&mut GlobalRuntimeState>,
        source: Option<&str>,
        name: &str,
        pos: Position,
    ) -> RhaiResultOf<SharedModule> {
        let st = &self.state;
        let folder = st
            .folder
            .as_ref()
            .ok_or_else(|| fault(ErrorKind::Import, crate::error::IMPORT_WITHOUT_FILE.into(), pos))?;
        // relative to the importing file: the one whose code runs the `import`
        // (named by its source, also when one of its functions runs later), else
        // the file being imported now, else the scene
        let importer = source
            .and_then(|src| lock(&st.imported).get(src).cloned())
            .or_else(|| lock(&st.import_stack).last().map(|(p, _, _)| p.clone()));
        let from = importer
            .and_then(|p| p.parent()?.strip_prefix(&folder.canonical).ok().map(Path::to_path_buf))
            .unwrap_or_default();
        let (canon, shown) = confine(folder, &from, name).map_err(|Refused(m, missing)| {
            // a file that does not exist yet is one of the run's files: a watcher
            // renders again when it appears
            if let Some(p) = missing {
                let mut files = lock(&st.files);
                if !files.contains(&p) {
                    files.push(p);
                }
            }
            // a path written from the scene's folder, in a file below it
            let hint = match confine(folder, Path::new(""), name) {
                Ok(_) if !from.as_os_str().is_empty() => format!(
                    " (imports are relative to the importing file, here {}: write the path from there)",
                    folder.shown.join(&from).display()
                ),
                _ => String::new(),
            };
            fault(ErrorKind::Import, format!("{m}{hint}"), pos)
        })?;
        lock(&st.imported).insert(shown.clone(), canon.clone());
        let cached = lock(&st.modules).get(&canon).cloned();
        if let Some((m, held)) = cached {
            hold(st, held, (source, pos), name)?;
            return Ok(m);
        }
        {
            let stack = lock(&st.import_stack);
            if let Some(at) = stack.iter().position(|(p, _, _)| p == &canon) {
                let chain: Vec<&str> = stack[at..].iter().map(|(_, shown, _)| shown.as_str()).collect();
                let msg = if chain.len() == 1 {
                    format!("cannot import \"{name}\": it imports itself")
                } else {
                    format!(
                        "cannot import \"{name}\": the imports go round in a circle ({} → {shown})",
                        chain.join(" → ")
                    )
                };
                return Err(fault(ErrorKind::Import, msg, pos));
            }
        }
        let text = crate::read_script(&canon).map_err(|e| {
            fault(ErrorKind::Import, format!("cannot read {shown}: {}", crate::error::tidy(&e.to_string())), pos)
        })?;
        if let Some((line, col, msg)) = crate::too_long(&text) {
            return Err(fault(
                ErrorKind::Limit(None),
                format!("cannot import \"{name}\": {shown}:{line}:{col}: {msg}"),
                pos,
            ));
        }
        st.add_source(shown.clone(), canon.clone(), text.clone());
        let in_module = |e: Box<EvalAltResult>| Box::new(EvalAltResult::ErrorInModule(shown.clone(), e, pos));
        if let Some((e, at)) = crate::error::open_comment(&text) {
            return Err(in_module(Box::new(EvalAltResult::ErrorParsing(e, at))));
        }
        let mut ast = engine.compile(&text).map_err(|e| in_module(Box::new(EvalAltResult::ErrorParsing(*e.0, e.1))))?;
        ast.set_source(shown.clone());
        crate::record_fns(st, &ast, true, &shown);
        if let Some(t) = &st.trace {
            lock(t).add(&ast);
        }
        lock(&st.import_stack).push((canon.clone(), shown.clone(), 1));
        let mut scope = Scope::new();
        let result = match global {
            Some(g) => Module::eval_ast_as_new_raw(engine, &mut scope, g, &ast),
            None => Module::eval_ast_as_new(scope, &ast, engine),
        };
        let held = {
            let mut stack = lock(&st.import_stack);
            let at = stack.iter().position(|(p, _, _)| p == &canon);
            at.map_or(1, |i| stack.remove(i).2)
        };
        let module: SharedModule = result.map_err(in_module)?.into();
        lock(&st.modules).insert(canon, (module.clone(), held));
        hold(st, held, (source, pos), name)?;
        Ok(module)
    }
}

impl ModuleResolver for Resolver {
    fn resolve(&self, engine: &Engine, source: Option<&str>, path: &str, pos: Position) -> RhaiResultOf<SharedModule> {
        self.load(engine, None, source, path, pos)
    }

    fn resolve_raw(
        &self,
        engine: &Engine,
        global: &mut GlobalRuntimeState,
        _scope: &mut Scope,
        path: &str,
        pos: Position,
    ) -> RhaiResultOf<SharedModule> {
        let source = global.source().map(str::to_string);
        self.load(engine, Some(global), source.as_deref(), path, pos)
    }
}
