//! The HTML report's film-stack section (results/films.rs): what each stack
//! passes, sends back and absorbs, the recycling figures, and the state of
//! the light entering its rear polarizer.

use std::fmt::Write;

use super::format::est;
use super::svg::esc;
use crate::results::films::StackSummary;
use crate::tally::Estimate;

pub(crate) fn film_section(h: &mut String, s: &StackSummary) {
    let _ = write!(
        h,
        "<h2>Film stack over {}</h2><p class=\"small\">From the face outward: {}. Traced as layers at the face in the forward pass (gaps of the ambient between films; films' thickness neglected laterally). W ± SE over batches.</p>",
        esc(&s.face),
        s.films
            .iter()
            .map(|f| esc(f))
            .collect::<Vec<_>>()
            .join(" → ")
    );
    let pct = |e: Estimate| {
        format!(
            "{} %",
            est(Estimate {
                mean: 100.0 * e.mean,
                std_err: 100.0 * e.std_err
            })
        )
    };
    let _ = write!(
        h,
        "<table><tr><th>flow</th><th>value ± SE</th></tr>\
         <tr><td>entering from the face (every entry)</td><td>{} W</td></tr>\
         <tr><td>usable: out of the top</td><td>{} W ({} lm)</td></tr>\
         <tr><td>out of the top at the first visit</td><td>{} W</td></tr>\
         <tr><td>sent back toward the face (first time / every time)</td><td>{} W / {} W</td></tr>\
         <tr><td>usable after being sent back</td><td>{} W</td></tr>\
         <tr><td>of the flux sent back, returned usable</td><td>{}</td></tr>\
         <tr><td>recycling gain: usable / first visit</td><td>{}</td></tr>",
        est(s.entered_w),
        est(s.usable_w),
        est(s.usable_lm),
        est(s.first_pass_w),
        est(s.returned_first_w),
        est(s.returned_w),
        est(s.recycled_usable_w),
        pct(s.recycled_fraction),
        est(s.recycling_gain),
    );
    for (f, a) in s.films.iter().zip(&s.absorbed_w) {
        let _ = write!(
            h,
            "<tr><td>absorbed in {}</td><td>{} W</td></tr>",
            esc(f),
            est(*a)
        );
    }
    if let Some(r) = &s.rear_polarizer {
        let _ = write!(
            h,
            "<tr><td>entering the rear polarizer (film {})</td><td>{} W</td></tr>\
             <tr><td>passed by it</td><td>{}</td></tr>",
            r.film + 1,
            est(r.entering_w),
            pct(r.passed_fraction)
        );
        match (r.dolp, r.angle_deg) {
            (Some(d), Some(a)) => {
                let _ = write!(
                    h,
                    "<tr><td>its light's degree of linear polarization (in its axis frame)</td><td>{}</td></tr>\
                     <tr><td>its light's polarization direction (° from the face's u axis)</td><td>{}</td></tr>",
                    pct(d),
                    est(a)
                );
            }
            _ => h.push_str(
                "<tr><td>polarization of its light</td><td>not traced (scalar run)</td></tr>",
            ),
        }
    }
    h.push_str("</table>");
}
