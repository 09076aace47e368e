//! Every output file's name, from its observer's kind and name: one rule,
//! `<what>-<observer>.<extension>`, for every observer of every kind (the
//! first far field as much as the others). The summary's entries, the
//! writers and the HTML report all ask here.

/// What an observer's file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// A far field's table (CSV), its C-γ files (IES, LDT), its polar plot (PNG).
    Goniometric,
    /// A far field's colour per θ ring.
    ColourOverAngle,
    /// A far field's degree of linear polarization (PNG).
    Polarization,
    /// A far field over a face: its viewing-angle curves.
    ViewingAngle,
    /// A far field over a face: luminance and colour in every bin.
    Conoscope,
    /// A face map's luminance.
    Luminance,
    /// A face map's colour.
    Colour,
    /// A camera's image.
    Camera,
    /// An illuminance map's cells.
    Illuminance,
}

impl Output {
    fn stem(self) -> &'static str {
        match self {
            Output::Goniometric => "goniometric",
            Output::ColourOverAngle => "colour_over_angle",
            Output::Polarization => "polarization",
            Output::ViewingAngle => "viewing-angle",
            Output::Conoscope => "conoscope",
            Output::Luminance => "luminance",
            Output::Colour => "colour",
            Output::Camera => "camera",
            Output::Illuminance => "illuminance",
        }
    }
}

/// The file of `what` for observer `name`, with extension `ext`.
pub fn file_name(what: Output, name: &str, ext: &str) -> String {
    format!("{}-{name}.{ext}", what.stem())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first far field is named like every other observer.
    #[test]
    fn every_observer_names_its_files() {
        assert_eq!(
            file_name(Output::Goniometric, "far_field", "csv"),
            "goniometric-far_field.csv"
        );
        assert_eq!(file_name(Output::Camera, "view", "exr"), "camera-view.exr");
    }
}
