//! [`State`]: what one script run accumulates besides its value: the files it
//! read (with their text, for diagnostics), the materials it registered, where
//! it made each tagged part and each steep one (for warnings), the functions it
//! defined, and the import stack.
//!
//! The bindings are `Fn + Send + Sync` closures registered once per engine, and
//! the engine is built per load, so the state is shared behind an `Arc` with a
//! `Mutex` per part (the script is single-threaded; the locks are never held
//! while script code runs). Rejected: a thread-local, which would leak state
//! between loads on the same thread when a load fails half-way.

use crate::limits::Limits;
use crate::site::CallSite;
use crate::table::Call;
use sdfray_render::Material;
use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// Materials registered by the script.
#[derive(Default)]
pub(crate) struct Materials {
    /// Allocated tags with their materials, in order of first use.
    pub allocated: Vec<(u32, Material)>,
    /// Tags the script used as numbers.
    pub explicit: BTreeSet<u32>,
    /// Every tag below this one is allocated or explicit (so the search for a
    /// free tag starts here, not at 1: from 1 it made many materials cubic).
    pub taken_below: u32,
    /// The allocated tags by their material's text ([`material_text`]: equal
    /// texts mean equal materials): a search of `allocated` for each new material
    /// made 50 000 of them quadratic.
    pub by_text: HashMap<String, u32>,
}

/// A material's text, as a key: `{:?}` prints every float exactly (so equal texts
/// mean equal fields), with −0 written as 0, which `==` takes it to be (NaN
/// never gets here: materials are checked first).
fn material_text(m: &Material) -> String {
    let text = format!("{m:?}");
    // (`-0.0` as a whole number: not `-0.05`, not `-0.0e-5`)
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some(i) = rest.find("-0.0") {
        let after = &rest[i + 4..];
        let whole = !after.starts_with(|c: char| c.is_ascii_digit() || c == 'e');
        let before_ok = !rest[..i].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '.');
        out.push_str(&rest[..i]);
        out.push_str(if whole && before_ok { "0.0" } else { "-0.0" });
        rest = after;
    }
    out.push_str(rest);
    out
}

/// A function a script defines (for the messages about calls to it).
#[derive(Clone, Debug)]
pub(crate) struct ScriptFn {
    pub name: String,
    /// Its parameters: a closure's captured variables first, then those it declares.
    pub params: Vec<String>,
    /// How many of `params` a closure captured (0 for a function).
    pub captured: usize,
    /// Defined in an imported file (not the scene).
    pub imported: bool,
    /// The file it is defined in, as shown in messages.
    pub file: String,
    /// Callable from outside its file (`n::name`): not `private`.
    pub public: bool,
}

/// The folder imports are confined to.
#[derive(Clone)]
pub(crate) struct Folder {
    /// Its canonical path.
    pub canonical: PathBuf,
    /// How to show it (as the user gave it; empty for the current directory).
    pub shown: PathBuf,
}

/// State shared by the bindings of one run.
pub(crate) struct State {
    pub limits: Limits,
    pub folder: Option<Folder>,
    pub materials: Mutex<Materials>,
    /// (name as shown, text) of every file read.
    pub sources: Mutex<Vec<(String, String)>>,
    /// Every file read, in order, and imports that were missing (a watcher waits for them).
    pub files: Mutex<Vec<PathBuf>>,
    /// Functions the scripts define.
    pub script_fns: Mutex<Vec<ScriptFn>>,
    /// Files being imported, innermost last, canonical and as shown, each with
    /// the modules its imports hold so far (imports resolve against the
    /// innermost; a file already on it is a cycle).
    pub import_stack: Mutex<Vec<(PathBuf, String, u64)>>,
    /// Imported files: the name they are shown by (their source) to their canonical path.
    pub imported: Mutex<HashMap<String, PathBuf>>,
    /// Modules already evaluated, by canonical path, each with the modules it
    /// holds, itself included (see [`MAX_HELD_MODULES`](crate::resolver::MAX_HELD_MODULES)).
    pub modules: Mutex<HashMap<PathBuf, (std::sync::Arc<rhai::Module>, u64)>>,
    /// The import statements counted toward their files' held modules, by the
    /// importing file's shown name, line and column.
    pub held_by: Mutex<std::collections::HashSet<ImportSite>>,
    /// Where each tagged part (`shape.material(..)`) was made, by the part's
    /// [`Sdf::id`](sdfray_field::Sdf::id). Only that call makes tagged parts, so
    /// a part made later at a freed part's address replaces its entry.
    pub tagged: Mutex<HashMap<usize, CallSite>>,
    /// Where each call that returned a new part steeper than
    /// [`STEEP_PART`](sdfray_field::STEEP_PART) (not one it was given) made
    /// it, by the part's id; as with `tagged`, a part returned later at a freed
    /// one's address replaces its entry (a steep part a binding builds inside
    /// what it returns has none of its own: its steepness is what it returns).
    pub steep: Mutex<HashMap<usize, CallSite>>,
    /// Where each tag was first given a material by `scene.material(tag, ..)`.
    pub given: Mutex<std::collections::BTreeMap<u32, CallSite>>,
    /// What the debugger sees, in a second run that finds where a limit stopped
    /// the first ([`crate::locate`]); `None` in a first run.
    pub trace: Option<std::sync::Arc<Mutex<crate::locate::Trace>>>,
}

/// An import statement: the importing file's shown name, its line and column.
pub(crate) type ImportSite = (String, Option<usize>, Option<usize>);

/// Lock, ignoring poisoning (a panic elsewhere must not turn into another here).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl State {
    pub(crate) fn new(limits: Limits, folder: Option<Folder>) -> State {
        State {
            limits,
            folder,
            materials: Mutex::default(),
            sources: Mutex::default(),
            files: Mutex::default(),
            script_fns: Mutex::default(),
            import_stack: Mutex::default(),
            imported: Mutex::default(),
            modules: Mutex::default(),
            held_by: Mutex::default(),
            tagged: Mutex::default(),
            given: Mutex::default(),
            steep: Mutex::default(),
            trace: None,
        }
    }

    /// The tag of material `m`: an equal material's, or the lowest free one from 1.
    pub(crate) fn materials_tag_for(&self, m: Material) -> Result<u32, String> {
        let mut mats = lock(&self.materials);
        let text = material_text(&m);
        if let Some(&t) = mats.by_text.get(&text) {
            return Ok(t);
        }
        // (allocated tags are all below `taken_below`: each new one is the lowest
        // free tag at or past it)
        let mut tag = mats.taken_below.max(1);
        while mats.explicit.contains(&tag) {
            tag = tag.checked_add(1).ok_or("too many materials")?;
        }
        // (every tag a scene file gives is one the material AOV holds exactly)
        if tag > sdfray_render::MAX_EXACT_TAG {
            return Err(format!("too many materials: every tag from 1 to {} is taken", sdfray_render::MAX_EXACT_TAG));
        }
        mats.allocated.push((tag, m));
        mats.by_text.insert(text, tag);
        mats.taken_below = tag.checked_add(1).ok_or("too many materials")?;
        Ok(tag)
    }

    /// Record a tag the script uses as a number.
    pub(crate) fn materials_mark_explicit(&self, tag: u32) -> Result<(), String> {
        let mut mats = lock(&self.materials);
        // (from 1 up to `taken_below`, a tag is allocated or explicit)
        if (1..mats.taken_below).contains(&tag) && !mats.explicit.contains(&tag) {
            return Err(format!(
                "tag {tag} is already used by a material map; use another number (or maps everywhere)"
            ));
        }
        mats.explicit.insert(tag);
        Ok(())
    }

    /// Record that call `c` made the tagged part `id`.
    pub(crate) fn tagged_at(&self, id: usize, c: &Call) {
        lock(&self.tagged).insert(id, c.site());
    }

    /// Record that call `c` made the steep part `id`.
    pub(crate) fn steep_at(&self, id: usize, c: &Call) {
        lock(&self.steep).insert(id, c.site());
    }

    pub(crate) fn add_source(&self, shown: String, path: PathBuf, text: String) {
        lock(&self.sources).push((shown, text));
        let mut files = lock(&self.files);
        if !files.contains(&path) {
            files.push(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn a_material_s_text_writes_minus_zero_as_zero_and_nothing_else_changes() {
        let m = |c: Vec3, reflectivity: f32| Material { color: c, reflectivity, ..Material::default() };
        let (a, b) = (m(Vec3::new(0.0, 0.5, -0.05), 0.0), m(Vec3::new(-0.0, 0.5, -0.05), -0.0));
        assert_eq!(a, b);
        assert_eq!(material_text(&a), material_text(&b));
        // (neighbours of −0 keep their sign and digits)
        assert!(material_text(&b).contains("-0.05"), "{}", material_text(&b));
        for other in [m(Vec3::new(-0.01, 0.5, -0.05), 0.0), m(Vec3::new(0.0, 0.5, 0.05), 0.0)] {
            assert_ne!(material_text(&a), material_text(&other));
        }
        // equal materials share a tag, and the next one takes the next tag
        let st = State::new(Limits::default(), None);
        assert_eq!(st.materials_tag_for(a.clone()), Ok(1));
        assert_eq!(st.materials_tag_for(b), Ok(1));
        assert_eq!(st.materials_tag_for(m(Vec3::ONE, 0.0)), Ok(2));
        // an allocated tag cannot be taken as a number; an explicit one is skipped
        assert!(st.materials_mark_explicit(2).is_err());
        assert_eq!(st.materials_mark_explicit(3), Ok(()));
        assert_eq!(st.materials_mark_explicit(3), Ok(()));
        assert_eq!(st.materials_tag_for(m(Vec3::ZERO, 0.5)), Ok(4));
    }
}
