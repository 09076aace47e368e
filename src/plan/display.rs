//! The run plan as printed at start-up.

use super::record::Plan;

impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let list = |v: &[String]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        writeln!(f, "run plan:")?;
        writeln!(f, "  forward pass      on")?;
        if self.backward_pass {
            writeln!(f, "  backward pass     on:")?;
            for m in &self.luminance_maps {
                writeln!(f, "                      {m}")?;
            }
        } else {
            writeln!(
                f,
                "  backward pass     skipped (no observer needs query points)"
            )?;
        }
        if self.volume_transport.is_empty() {
            writeln!(f, "  volume transport  skipped (no media)")?;
        } else {
            writeln!(f, "  volume transport  {}", list(&self.volume_transport))?;
        }
        writeln!(f, "  polarization      {}", self.polarization)?;
        writeln!(
            f,
            "  spectral          {}{}",
            self.spectral,
            if self.dispersion {
                ", dispersive indices"
            } else {
                ""
            }
        )?;
        for p in &self.printed {
            writeln!(f, "  printed dots      {p}")?;
        }
        for r in &self.ray_files {
            writeln!(f, "  ray file          {r}")?;
        }
        for r in &self.scatter {
            writeln!(f, "  scatter           {r}")?;
        }
        for st in &self.film_stacks {
            writeln!(f, "  film stack        {st}")?;
        }
        if self.mesh_bvh.is_empty() {
            writeln!(f, "  mesh BVH          skipped (boxes only)")?;
        } else {
            writeln!(f, "  mesh BVH          {}", list(&self.mesh_bvh))?;
        }
        if !self.box_interiors.is_empty() {
            writeln!(
                f,
                "  box interiors     {} (exit found directly, smooth faces taken inline)",
                list(&self.box_interiors)
            )?;
        }
        writeln!(
            f,
            "  absorption        {:?}, max {} events per ray",
            self.absorption, self.max_events
        )?;
        writeln!(f, "  far field         {}", list(&self.far_fields))?;
        if let Some(p) = &self.pilot {
            writeln!(f, "  pilot             {}", p.why)?;
        }
        if let Some(w) = &self.weight_window {
            writeln!(f, "  weight window     {w}")?;
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}
