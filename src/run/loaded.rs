//! A device file read, validated and built into its scene: what every
//! command runs on, made in one place.

use std::path::Path;

use crate::device::Device;
use crate::scene::Scene;

pub struct Loaded {
    pub device: Device,
    pub scene: Scene,
}

impl Loaded {
    pub fn read(path: &Path) -> Result<Loaded, crate::Error> {
        let device = Device::load(path)?;
        let scene = Scene::build(&device, &path.display().to_string())?;
        Ok(Loaded { device, scene })
    }
}
