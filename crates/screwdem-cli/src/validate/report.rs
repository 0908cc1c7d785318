//! The validation report: `validation.md` and the self-contained `validation.html`.

use super::*;

pub(super) struct Report<'a> {
    pub(super) quick: bool,
    pub(super) date: &'a str,
    pub(super) wall_s: f64,
    pub(super) threads: usize,
    pub(super) sections: &'a [Section],
    pub(super) ctx: &'a Ctx,
}

impl Report<'_> {
    fn counts(&self) -> BTreeMap<&'static str, usize> {
        let mut m = BTreeMap::new();
        for r in self.sections.iter().flat_map(|s| &s.rows) {
            *m.entry(r.verdict.word()).or_insert(0) += 1;
        }
        m
    }

    fn headline(&self) -> String {
        let c = self.counts();
        let get = |k: &str| c.get(k).copied().unwrap_or(0);
        let failed_runs = self.ctx.cases.iter().filter(|c| c.error.is_some()).count();
        format!(
            "{} pass, {} fail, {} not measured, {} info; {} of {} runs failed",
            get("pass"),
            get("fail"),
            get("not-measured"),
            get("info"),
            failed_runs,
            self.ctx.cases.len()
        )
    }

    pub(super) fn markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# screwdem validation report\n");
        let _ = writeln!(
            md,
            "Suite: **{}** · date {} · screwdem {} · {} thread(s) · wall time {:.0} s\n",
            if self.quick { "quick" } else { "full" },
            self.date,
            env!("CARGO_PKG_VERSION"),
            self.threads,
            self.wall_s
        );
        let _ = writeln!(md, "**Result: {}.**\n", self.headline());
        if !self.ctx.sets.is_empty() {
            let _ = writeln!(
                md,
                "**Smoke test:** every case ran with the overrides `{}`; its verdicts do not validate anything.\n",
                self.ctx.sets.join(" ")
            );
        }
        let _ = writeln!(
            md,
            "Verdicts: *pass* / *fail* against the stated tolerance; *not-measured* when the run could not give the figure; *info* for a measured figure with no criterion.\n"
        );
        let _ = writeln!(md, "## Summary\n\n| check | quantity | verdict |\n|---|---|---|");
        for s in self.sections {
            for r in &s.rows {
                let _ = writeln!(md, "| {} | {} | **{}** |", s.name, cell(&r.quantity), r.verdict.word());
            }
        }
        for s in self.sections {
            let _ = writeln!(md, "\n## `{}`: {}\n\n{}\n", s.name, s.title, s.what);
            let _ = writeln!(
                md,
                "| quantity | reference | source | ours | difference | tolerance | verdict |\n|---|---|---|---|---|---|---|"
            );
            for r in &s.rows {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | **{}** |",
                    cell(&r.quantity),
                    cell(&r.reference),
                    cell(&r.source),
                    cell(&r.ours),
                    cell(&r.difference),
                    cell(&r.tolerance),
                    r.verdict.word()
                );
            }
            for n in &s.notes {
                let _ = writeln!(md, "\n{n}");
            }
            for (f, caption) in &s.figures {
                let _ = writeln!(md, "\n![{caption}]({f})\n\n*{caption}*");
            }
            if !s.runs.is_empty() {
                let _ = writeln!(
                    md,
                    "\nRuns: {}",
                    s.runs.iter().map(|r| format!("`runs/{r}`")).collect::<Vec<_>>().join(", ")
                );
            }
        }
        let _ = writeln!(
            md,
            "\n## Runs\n\n{RUNS_WALL}\n\n| case | overrides | wall (s) | particle-steps/s | outcome |\n|---|---|---|---|---|"
        );
        for c in &self.ctx.cases {
            let (wall, rate, outcome) = run_columns(c);
            let _ = writeln!(
                md,
                "| `runs/{}` | {} | {wall} | {rate} | {} |",
                c.name,
                cell(&c.sets.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(" ")),
                cell(&outcome),
            );
        }
        md
    }

    pub(super) fn html(&self) -> String {
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>screwdem validation</title>\n<style>\
             body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\
             table{{border-collapse:collapse;margin:1em 0;font-size:14px}}td,th{{border:1px solid #bbb;padding:4px 8px;vertical-align:top}}\
             th{{background:#eee}}.pass{{background:#d7f5d7}}.fail{{background:#f8d0d0}}.not-measured{{background:#eee}}.info{{background:#dde8f8}}\
             img{{max-width:100%;border:1px solid #ccc}}figure{{margin:1em 0}}code{{background:#f4f4f4}}</style></head><body>\n"
        );
        let _ = writeln!(h, "<h1>screwdem validation report</h1>");
        let _ = writeln!(
            h,
            "<p>Suite: <b>{}</b> · date {} · screwdem {} · {} thread(s) · wall time {:.0} s</p><p><b>Result: {}.</b></p>",
            if self.quick { "quick" } else { "full" },
            self.date,
            env!("CARGO_PKG_VERSION"),
            self.threads,
            self.wall_s,
            esc(&self.headline())
        );
        if !self.ctx.sets.is_empty() {
            let _ = writeln!(
                h,
                "<p><b>Smoke test:</b> every case ran with the overrides <code>{}</code>; its verdicts do not validate anything.</p>",
                esc(&self.ctx.sets.join(" "))
            );
        }
        for s in self.sections {
            let _ = writeln!(h, "<h2><code>{}</code>: {}</h2><p>{}</p>", esc(s.name), esc(&s.title), esc(&s.what));
            let _ = writeln!(
                h,
                "<table><tr><th>quantity</th><th>reference</th><th>source</th><th>ours</th><th>difference</th><th>tolerance</th><th>verdict</th></tr>"
            );
            for r in &s.rows {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"{}\"><b>{}</b></td></tr>",
                    esc(&r.quantity),
                    esc(&r.reference),
                    esc(&r.source),
                    esc(&r.ours),
                    esc(&r.difference),
                    esc(&r.tolerance),
                    r.verdict.word(),
                    r.verdict.word()
                );
            }
            let _ = writeln!(h, "</table>");
            for n in &s.notes {
                let _ = writeln!(h, "{}", markdown_block(n));
            }
            for (f, caption) in &s.figures {
                match std::fs::read(self.ctx.out.join(f)) {
                    Ok(bytes) => {
                        let _ = writeln!(
                            h,
                            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>",
                            esc(caption),
                            base64(&bytes),
                            esc(caption)
                        );
                    }
                    Err(e) => {
                        let _ = writeln!(h, "<p>(figure {} missing: {})</p>", esc(f), esc(&e.to_string()));
                    }
                }
            }
            if !s.runs.is_empty() {
                let _ = writeln!(
                    h,
                    "<p>Runs: {}</p>",
                    s.runs.iter().map(|r| format!("<code>runs/{}</code>", esc(r))).collect::<Vec<_>>().join(", ")
                );
            }
        }
        let _ = writeln!(
            h,
            "<h2>Runs</h2><p>{RUNS_WALL}</p><table><tr><th>case</th><th>overrides</th><th>wall (s)</th><th>particle-steps/s</th><th>outcome</th></tr>"
        );
        for c in &self.ctx.cases {
            let (wall, rate, outcome) = run_columns(c);
            let _ = writeln!(
                h,
                "<tr><td><code>runs/{}</code></td><td><code>{}</code></td><td>{wall}</td><td>{rate}</td><td>{}</td></tr>",
                esc(&c.name),
                esc(&c.sets.join(" ")),
                esc(&outcome)
            );
        }
        let _ = writeln!(h, "</table></body></html>");
        h
    }
}

/// What the runs table's wall-time column means.
const RUNS_WALL: &str = "Wall time: the run's own, all of its pieces (resumes, earlier invocations) included; \
                         for a case that did not finish, this invocation's.";

/// A case's wall time (s), particle-steps per second and outcome, for the runs table.
fn run_columns(c: &CaseRecord) -> (String, String, String) {
    let own = |key| c.summary.as_ref().and_then(|v| num(v, key));
    let wall = own("wall_time_s").unwrap_or(c.wall_s);
    let rate = own("particle_steps_per_second").map_or("—".into(), |r| format!("{r:.2e}"));
    let outcome = match (&c.error, c.reused) {
        (Some(e), _) => format!("FAILED: {e}"),
        (None, true) => "ok (reused)".into(),
        (None, false) => "ok".into(),
    };
    (format!("{wall:.1}"), rate, outcome)
}

/// Text safe in a Markdown table cell.
pub(super) fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A note as HTML: a Markdown table becomes an HTML table, other text a paragraph.
pub(super) fn markdown_block(text: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('|') {
            if t.starts_with("|---") {
                continue;
            }
            if !in_table {
                out.push_str("<table>");
                in_table = true;
            }
            let cells: Vec<&str> = t.trim_matches('|').split('|').map(str::trim).collect();
            out.push_str("<tr>");
            for c in cells {
                let _ = write!(out, "<td>{}</td>", esc(c));
            }
            out.push_str("</tr>");
        } else {
            if in_table {
                out.push_str("</table>");
                in_table = false;
            }
            if !t.is_empty() {
                let _ = write!(out, "<p>{}</p>", esc(t));
            }
        }
    }
    if in_table {
        out.push_str("</table>");
    }
    out
}

/// Standard base64 (RFC 4648) with padding.
pub(super) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        s.push(A[(n >> 18) as usize & 63] as char);
        s.push(A[(n >> 12) as usize & 63] as char);
        s.push(if chunk.len() > 1 { A[(n >> 6) as usize & 63] as char } else { '=' });
        s.push(if chunk.len() > 2 { A[n as usize & 63] as char } else { '=' });
    }
    s
}
