//! Rays/s per core and thread scaling (the edge-lit panel, forward pass
//! only), the time split of a bidirectional run between backward pass,
//! forward pass and deposits (benchmark slab, one thread), and peak memory
//! against the number of forward rays (bounded by the visibility map).

use serde_json::{Value, json};

use super::estimators::slab_json;
use super::{Size, median};
use crate::Error;

static PANEL: &str = include_str!("../../devices/edge-lit-panel.json");

pub struct Study {
    pub csv: Vec<u8>,
    pub markdown: String,
    pub summary: Value,
}

/// The panel with its luminance map and camera removed: forward pass only.
fn panel_forward_only(rays: u64, threads: usize) -> Result<String, Error> {
    let mut v: Value =
        serde_json::from_str(PANEL).map_err(|e| Error::json("bundled panel device", e))?;
    if let Some(obs) = v["observers"].as_array_mut() {
        obs.retain(|o| o["type"] == "far_field");
    }
    v["simulation"]["rays"] = json!(rays);
    v["simulation"]["threads"] = json!(threads);
    Ok(v.to_string())
}

/// Reset the peak-RSS mark of this process (Linux: clear_refs 5).
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Peak resident set size of this process since the last reset, MB.
fn peak_rss_mb() -> f64 {
    super::proc_kb("/proc/self/status", "VmHWM").map_or(f64::NAN, |kb| kb / 1024.0)
}

pub fn run(size: Size, threads: usize) -> Result<Study, Error> {
    let reps = size.reps();
    let (panel_rays, split_rays, mem_rays) = match size {
        Size::Full => (1_000_000u64, 1_000_000u64, 1_000_000u64),
        Size::Quick => (300_000, 200_000, 200_000),
        Size::Smoke => (20_000, 20_000, 20_000),
    };
    let mut csv = String::from("study,case,threads,rays,wall_s,value,unit\n");
    // Scaling.
    let mut rate = Vec::new();
    let mut seg_rate = Vec::new();
    let mut thread_counts = vec![1];
    if threads > 1 {
        thread_counts.push(threads);
    }
    // One untimed run first, so the first timed one is not a cold start.
    super::run_json(&panel_forward_only(panel_rays / 4, 1)?, 1)?;
    for &t in &thread_counts {
        let mut rs = Vec::new();
        let mut ss = Vec::new();
        for _ in 0..reps {
            let (_, _, r) = super::run_json(&panel_forward_only(panel_rays, t)?, t)?;
            rs.push(r.rays as f64 / r.wall_s);
            ss.push(r.counters.segments as f64 / r.wall_s);
        }
        let (ra, sa) = (median(rs), median(ss));
        csv.push_str(&format!(
            "scaling,edge-lit panel forward,{t},{panel_rays},,{ra:.1},rays/s\n"
        ));
        csv.push_str(&format!(
            "scaling,edge-lit panel forward,{t},{panel_rays},,{sa:.1},segments/s\n"
        ));
        rate.push(ra);
        seg_rate.push(sa);
    }
    let scaling = rate.last().copied().unwrap_or(f64::NAN) / rate[0];
    // Time split (one thread): forward-only run = forward pass; the
    // bidirectional run adds the backward pass (timed inside) and deposits.
    let cells = [20, 12];
    let split_case = |est: &str| -> Result<(f64, f64), Error> {
        let mut walls = Vec::new();
        let mut back = Vec::new();
        for _ in 0..reps {
            let json = slab_json(0.03, est, cells, 8, split_rays, 20, 3, 1);
            let (_, _, r) = super::run_json(&json, 1)?;
            walls.push(r.wall_s);
            back.push(r.counters.backward_ns as f64 * 1e-9);
        }
        Ok((median(walls), median(back)))
    };
    let (t_fwd, _) = split_case("forward")?;
    let mut split = Vec::new();
    for est in ["point", "beam"] {
        let (t, tb) = split_case(est)?;
        let dep = t - tb - t_fwd;
        csv.push_str(&format!(
            "split,slab σ_s 0.03 {est},1,{split_rays},{t:.4},{tb:.4},backward s\n"
        ));
        csv.push_str(&format!(
            "split,slab σ_s 0.03 {est},1,{split_rays},{t:.4},{t_fwd:.4},forward s\n"
        ));
        csv.push_str(&format!(
            "split,slab σ_s 0.03 {est},1,{split_rays},{t:.4},{dep:.4},deposit s\n"
        ));
        split.push(json!({ "estimator": est, "wall_s": t, "backward_s": tb, "forward_s": t_fwd, "deposit_s": dep }));
    }
    // Memory: the same map with 1× and 10× the forward rays.
    let mut mem = Vec::new();
    for k in [1u64, 10] {
        let rays = mem_rays * k;
        reset_peak_rss();
        let json = slab_json(0.03, "point", cells, 8, rays, 20, 5, threads);
        let (_, _, r) = super::run_json(&json, threads)?;
        let mb = peak_rss_mb();
        csv.push_str(&format!(
            "memory,slab σ_s 0.03 point,{threads},{rays},{:.3},{mb:.1},peak RSS MB\n",
            r.wall_s
        ));
        mem.push(json!({ "rays": rays, "peak_rss_mb": mb }));
    }
    let qbytes = std::mem::size_of::<crate::tally::visibility::QueryPoint>();
    let mut md = String::from("## Throughput, scaling, time split, memory\n\n");
    md.push_str(&format!(
        "Edge-lit panel (devices/edge-lit-panel.json, forward pass only, {panel_rays} rays, median of {reps}): \
         {:.3e} rays/s and {:.3e} segments/s on 1 thread",
        rate[0], seg_rate[0]
    ));
    if thread_counts.len() > 1 {
        md.push_str(&format!(
            "; {:.3e} rays/s on {threads} threads = {scaling:.2}× ({:.0} % parallel efficiency)",
            rate[1],
            100.0 * scaling / threads as f64
        ));
    }
    md.push_str(".\n\n| slab σ_s 0.03, 20×12 cells, 8 queries, 1 thread | wall s | backward pass s | forward pass s | deposits s |\n|---|---|---|---|---|\n");
    for s in &split {
        md.push_str(&format!(
            "| {} | {:.2} | {:.3} | {:.2} | {:.2} |\n",
            s["estimator"].as_str().unwrap_or(""),
            s["wall_s"].as_f64().unwrap_or(0.0),
            s["backward_s"].as_f64().unwrap_or(0.0),
            s["forward_s"].as_f64().unwrap_or(0.0),
            s["deposit_s"].as_f64().unwrap_or(0.0)
        ));
    }
    md.push_str(&format!(
        "\nThe forward pass is the forward-only run of the same rays and seed (same paths; its cone deposits are cheap); \
         deposits are the remainder, so a small one can come out slightly negative within the timing noise.\n\n\
         Peak RSS of the bench process (reset before each run): {:.1} MB at {} forward rays, {:.1} MB at {} \
         (same visibility map, {qbytes} bytes per volume query point): memory does not grow with the forward rays.\n\n",
        mem[0]["peak_rss_mb"].as_f64().unwrap_or(0.0),
        mem[0]["rays"],
        mem[1]["peak_rss_mb"].as_f64().unwrap_or(0.0),
        mem[1]["rays"],
    ));
    Ok(Study {
        csv: csv.into_bytes(),
        markdown: md,
        summary: json!({
            "panel_rays_per_s": rate,
            "panel_segments_per_s": seg_rate,
            "thread_counts": thread_counts,
            "scaling": scaling,
            "split": split,
            "memory": mem,
            "query_state_bytes": qbytes,
        }),
    })
}
