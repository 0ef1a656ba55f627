//! The bench report: the printed table and the throughput plot.

use sph_op::Result;
use std::path::Path;

/// Effective GB/s of each case family and the triads against working-set size.
pub(super) fn plot_throughput(r: &serde_json::Value, path: &Path) -> Result<()> {
    use sph_op::plot::{LinePlot, Series};
    let mut groups: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let (mut tx, mut t1, mut t2) = (Vec::new(), Vec::new(), Vec::new());
    for c in r["cases"].as_array().into_iter().flatten() {
        let x = &c["result"];
        let ws = x["bytes_per_step"].as_f64().unwrap_or(f64::NAN) / 1e6;
        let gbs = x["throughput"]["gb_per_s"].as_f64().unwrap_or(f64::NAN);
        let dim = x["case"]["cells"].as_array().map_or(0, |v| v.len());
        let label = format!(
            "sph-op {}-D {} {}",
            dim,
            x["case"]["width"].as_str().unwrap_or("?"),
            x["case"]["storage"].as_str().unwrap_or("?"),
        );
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => {
                g.1.push(ws);
                g.2.push(gbs);
            }
            None => groups.push((label, vec![ws], vec![gbs])),
        }
        tx.push(ws);
        t1.push(c["triad_1thread_gb_s"].as_f64().unwrap_or(f64::NAN));
        t2.push(c["triad_2thread_gb_s"].as_f64().unwrap_or(f64::NAN));
    }
    let mut order: Vec<usize> = (0..tx.len()).collect();
    order.sort_by(|&i, &j| tx[i].total_cmp(&tx[j]));
    let pick = |v: &[f64]| order.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let mut plot = LinePlot::new(
        "Step throughput (traffic model) and STREAM triad, same working sets",
        "working set per step (MB)",
        "GB/s",
    )
    .log_x(true)
    .log_y(true)
    .series(Series::dashed("triad, 2 threads", pick(&tx), pick(&t2)))
    .series(Series::dashed("triad, 1 thread", pick(&tx), pick(&t1)));
    for (label, x, y) in groups {
        plot = plot.series(Series::points(label, x, y));
    }
    plot.render_png(path, 1100, 650)
}

pub(super) fn print_table(r: &serde_json::Value) {
    println!(
        "machine: {} ({} threads)",
        r["machine"]["cpu"].as_str().unwrap_or("?"),
        r["machine"]["threads"]
    );
    println!(
        "{:<20} {:>10} {:>10} {:>9} {:>10} {:>9} {:>8} {:>8} {:>6} {:>8} {:>9} {:>7}",
        "case",
        "unknowns",
        "nnz",
        "ms/step",
        "Munk-st/s",
        "Gnnz/s",
        "GB/s",
        "triad2",
        "ratio",
        "triad1",
        "Mpairs/s",
        "mem/id"
    );
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    for c in r["cases"].as_array().into_iter().flatten() {
        let x = &c["result"];
        let mem = x["peak_rss"]
            .as_f64()
            .map(|p| p / f(&x["ideal_bytes"]))
            .unwrap_or(f64::NAN);
        println!(
            "{:<20} {:>10} {:>10} {:>9.3} {:>10.1} {:>9.3} {:>8.2} {:>8.2} {:>6.2} {:>8.2} {:>9.2} {:>7.2}",
            x["case"]["name"].as_str().unwrap_or("?"),
            x["unknowns"],
            x["nnz"],
            1e3 * f(&x["throughput"]["seconds_per_step"]),
            f(&x["throughput"]["unknown_steps_per_s"]) / 1e6,
            f(&x["throughput"]["nnz_per_s"]) / 1e9,
            f(&x["throughput"]["gb_per_s"]),
            f(&c["triad_2thread_gb_s"]),
            f(&c["ratio_to_triad"]),
            f(&c["triad_1thread_gb_s"]),
            f(&x["pairs_per_s"]) / 1e6,
            mem,
        );
        if let Some(s) = c["scipy"].as_object() {
            if let Some(sp) = s.get("speedup") {
                println!(
                    "{:<20} scipy.sparse: {:.1} M unknown-steps/s, sph-op is {:.2}x",
                    "",
                    f(&s["unknown_steps_per_s"]) / 1e6,
                    f(sp)
                );
            } else if let Some(sk) = s.get("skipped") {
                println!("{:<20} scipy skipped: {}", "", sk);
            }
        }
    }
    for m in r["meep"]["runs"].as_array().into_iter().flatten() {
        let mb = |v: &serde_json::Value| f(v) / 1e6;
        let grid = if m["dim"] == 3 {
            format!("3-D {}³", m["n"])
        } else {
            format!("TMz {}²", m["n"])
        };
        println!(
            "MEEP {grid} on {} rank(s): {:.1} M cell-steps/s (best block {:.1}, load {:.1}); sph-op csr {:.1} ({:.2}x), stencil {:.1} ({:.2}x); peak memory MEEP {:.0} MB, sph-op stencil {:.0} MB ({:.2}x; stepping phase {:.0} MB, {:.2}x)",
            m["ranks"],
            mb(&m["meep_cell_steps_per_s"]),
            mb(&m["meep_cell_steps_per_s_best"]),
            f(&m["load_avg_1min"]),
            mb(&m["csr_cell_steps_per_s"]),
            f(&m["csr_ratio"]),
            mb(&m["stencil_cell_steps_per_s"]),
            f(&m["stencil_ratio"]),
            mb(&m["meep_peak_rss_bytes"]),
            mb(&m["stencil_peak_rss_bytes"]),
            f(&m["stencil_peak_rss_bytes"]) / f(&m["meep_peak_rss_bytes"]),
            mb(&m["stencil_stepping_peak_rss_bytes"]),
            f(&m["stencil_stepping_peak_rss_bytes"]) / f(&m["meep_peak_rss_bytes"]),
        );
    }
    for s in r["meep"]["skipped"].as_array().into_iter().flatten() {
        println!("MEEP skipped: {}", s.as_str().unwrap_or("?"));
    }
    let io = &r["operator_file"];
    println!(
        "operator file {:.2} GB: write {:.2} GB/s (with fsync), load {:.2} GB/s from the page cache, peak memory while loading {:.2}x the file",
        f(&io["write"]["bytes"]) / 1e9, f(&io["write"]["gb_per_s"]), f(&io["read"]["gb_per_s"]), f(&io["read"]["peak_over_file"])
    );
    let a = &r["active_set"];
    println!(
        "active set, {}: full {:.4} s, active {:.4} s, speedup {:.1}x, rows updated {} vs {}, fields identical: {}",
        a["scene"].as_str().unwrap_or(""), f(&a["full_s"]), f(&a["active_s"]), f(&a["speedup"]),
        a["rows_updated_full"], a["rows_updated_active"], a["fields_identical"]
    );
}
