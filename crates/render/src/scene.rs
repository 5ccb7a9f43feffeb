//! [`Scene`]: a field with materials, lights, a camera and settings; and
//! [`Compiled`], the scene with its tapes, ready to render many times.
//!
//! Rejected: compiling in every render (a scene's tapes are the same for every
//! frame, and the explorer renders one compiled scene many times).

use crate::camera::Camera;
use crate::error::{Part, RenderError};
use crate::light::Light;
use crate::material::Material;
use crate::settings::RenderSettings;
use glam::Vec3;
use sdfray_field::{Dim, MaterialTape, Sdf, Tape};

/// Everything needed to render a picture.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The geometry (a 3D field).
    pub field: Sdf,
    /// Materials by tag; tags without an entry use [`Material::default`].
    pub materials: Vec<(u32, Material)>,
    /// The camera.
    pub camera: Camera,
    /// The lights.
    pub lights: Vec<Light>,
    /// How to render.
    pub settings: RenderSettings,
}

impl Scene {
    /// A scene of `field` with a default camera, one sun and default settings.
    pub fn new(field: Sdf) -> Scene {
        Scene {
            field,
            materials: Vec::new(),
            camera: Camera::default(),
            lights: vec![Light::sun(Vec3::new(-0.5, 0.8, -0.3))],
            settings: RenderSettings::default(),
        }
    }

    /// Replace the camera.
    pub fn with_camera(mut self, c: Camera) -> Scene {
        self.camera = c;
        self
    }

    /// Replace the lights.
    pub fn with_lights(mut self, l: Vec<Light>) -> Scene {
        self.lights = l;
        self
    }

    /// Set the material of a tag.
    pub fn with_material(mut self, tag: u32, m: Material) -> Scene {
        self.set_material(tag, m);
        self
    }

    /// Give `tag` the material `m`, replacing the one it had.
    pub fn set_material(&mut self, tag: u32, m: Material) {
        self.materials.retain(|(t, _)| *t != tag);
        self.materials.push((tag, m));
    }

    /// Replace the settings.
    pub fn with_settings(mut self, s: RenderSettings) -> Scene {
        self.settings = s;
        self
    }

    /// The material of `tag`.
    pub fn material(&self, tag: u32) -> Material {
        self.materials.iter().find(|(t, _)| *t == tag).map(|(_, m)| m.clone()).unwrap_or_default()
    }

    /// Validate and compile the scene's tapes.
    pub fn compile(&self) -> Result<Compiled, RenderError> {
        self.field.check()?;
        if self.field.dim() != Dim::D3 {
            return Err(RenderError::invalid(
                Part::Field,
                "a 2D field cannot be rendered in 3D: use `sdfray figure`, or extrude or revolve it",
            ));
        }
        self.validate()?;
        let tape = self.field.compile()?;
        let materials = self.field.compile_materials()?;
        // (a map of the materials, the first of a tag winning as in `material`: a
        // search of the list for each of 50 000 tags was quadratic)
        let by_tag: std::collections::HashMap<u32, &Material> =
            self.materials.iter().rev().map(|(t, m)| (*t, m)).collect();
        let mats =
            materials.tags.iter().map(|t| by_tag.get(t).map_or_else(Material::default, |m| (*m).clone())).collect();
        Ok(Compiled { scene: self.clone(), tape, materials, mats, lipschitz: self.field.lipschitz() })
    }

    /// Check the camera, settings, lights and materials (what [`Scene::compile`]
    /// checks besides the field).
    pub fn validate(&self) -> Result<(), RenderError> {
        self.camera.validate().map_err(|e| RenderError::invalid(Part::Camera, e))?;
        self.settings.validate().map_err(|e| RenderError::invalid(Part::Settings, e))?;
        for (i, l) in self.lights.iter().enumerate() {
            l.validate().map_err(|e| RenderError::invalid(Part::Light(i), e))?;
        }
        if self.lights.len() > 64 {
            let n = self.lights.len();
            return Err(RenderError::invalid(Part::Light(n), format!("at most 64 lights, got {n}")));
        }
        for &(tag, ref m) in &self.materials {
            m.validate().map_err(|e| RenderError::invalid(Part::Material(tag), e))?;
        }
        Ok(())
    }
}

/// A validated scene with its compiled tapes. The field is frozen with its
/// tapes: read it with [`Compiled::scene`], and compile a new scene to change
/// it. What shading reads and no tape depends on (the camera, settings, lights
/// and materials) can be changed in place, without compiling again;
/// [`crate::render`] checks it again.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub(crate) scene: Scene,
    pub(crate) tape: Tape,
    pub(crate) materials: MaterialTape,
    /// The material of each tag in `materials.tags`, in order.
    pub(crate) mats: Vec<Material>,
    pub(crate) lipschitz: f32,
}

impl Compiled {
    /// The scene compiled.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The distance tape.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// The distance-and-material-weights tape, with the tags the field uses.
    pub fn material_tape(&self) -> &MaterialTape {
        &self.materials
    }

    /// The field's Lipschitz bound.
    pub fn lipschitz(&self) -> f32 {
        self.lipschitz
    }

    /// The camera, to move without compiling again.
    pub fn camera_mut(&mut self) -> &mut Camera {
        &mut self.scene.camera
    }

    /// The settings, to change without compiling again.
    pub fn settings_mut(&mut self) -> &mut RenderSettings {
        &mut self.scene.settings
    }

    /// The lights, to change without compiling again.
    pub fn lights_mut(&mut self) -> &mut Vec<Light> {
        &mut self.scene.lights
    }

    /// Give `tag` the material `m` (as [`Scene::with_material`]), without
    /// compiling again.
    pub fn set_material(&mut self, tag: u32, m: Material) {
        self.scene.set_material(tag, m);
        // (only that tag's entries change: every tag looked up again was a search
        // of the list per tag, quadratic in a cloud of 100 000 colours)
        let m = self.scene.material(tag);
        for (slot, _) in self.mats.iter_mut().zip(&self.materials.tags).filter(|(_, t)| **t == tag) {
            *slot = m.clone();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(s: &Scene) -> Option<Part> {
        match s.compile() {
            Err(RenderError::Invalid { part, .. }) => Some(part),
            _ => None,
        }
    }

    #[test]
    fn an_invalid_scene_names_the_part_that_is_wrong() {
        let good = Scene::new(sdfray_field::sphere(1.0));
        assert!(good.compile().is_ok());
        assert_eq!(part(&Scene::new(sdfray_field::circle(1.0))), Some(Part::Field));
        let eye = good.camera.eye;
        assert_eq!(part(&good.clone().with_camera(Camera::look_at(eye, eye, 40.0))), Some(Part::Camera));
        let mut s = good.clone();
        s.settings.exposure = -1.0;
        assert_eq!(part(&s), Some(Part::Settings));
        let lights = vec![Light::sun(Vec3::Y), Light::sun(Vec3::ZERO)];
        assert_eq!(part(&good.clone().with_lights(lights)), Some(Part::Light(1)));
        assert_eq!(part(&good.clone().with_lights(vec![Light::sun(Vec3::Y); 65])), Some(Part::Light(65)));
        let m = Material { reflectivity: 2.0, ..Material::default() };
        assert_eq!(part(&good.with_material(7, m)), Some(Part::Material(7)));
    }

    #[test]
    fn a_material_set_after_compiling_is_the_one_a_compile_gives() {
        use sdfray_field::sphere;
        let red = Material { color: Vec3::X, ..Material::default() };
        let field = sphere(1.0).tag(1) | sphere(0.5).tag(2).translate(Vec3::X * 2.0) | sphere(0.3).tag(1);
        let scene = Scene::new(field).with_material(1, red.clone());
        let mut c = scene.compile().unwrap();
        // (a new tag's, and one replaced; the other tags' stay)
        let blue = Material { color: Vec3::Z, ..Material::default() };
        c.set_material(2, blue.clone());
        c.set_material(1, blue.clone());
        let fresh = scene.with_material(2, blue.clone()).with_material(1, blue).compile().unwrap();
        assert_eq!(c.mats, fresh.mats);
        assert_eq!(c.materials.tags, fresh.materials.tags);
    }
}
