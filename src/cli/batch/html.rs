//! `index.html`: the summary as a page that opens in any browser from the out folder, with no
//! script, no network and nothing outside the folder: one table row per job, worst first, the
//! thumbnail linking to the picture, the GLB and the report linked.

use super::summary::{Row, RowMeasures, Status, Summary};
use std::fmt::Write;

/// Text for HTML (element content and quoted attributes).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// A relative link: each path segment percent-encoded where a URL needs it.
fn href(file: &str) -> String {
    let mut out = String::new();
    for b in file.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// `copy → solved` of one measure.
fn pair(r: &Row, digits: usize, get: impl Fn(&RowMeasures) -> Option<f64>) -> String {
    let c = r.copy.as_ref().and_then(&get);
    let s = r.solved.as_ref().and_then(&get);
    if c.is_none() && s.is_none() {
        return "–".into();
    }
    format!("{} → {}", num(c, digits), num(s, digits))
}

/// Penetration copy → solved, with the source's own beneath.
fn penetration(r: &Row) -> String {
    let own = r.source.as_ref().map_or(String::new(), |m| {
        format!(
            "<br><span class=\"muted\">source {:.2}</span>",
            m.penetration_pct
        )
    });
    format!("{}{own}", pair(r, 2, |m| Some(m.penetration_pct)))
}

const STYLE: &str = "body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}\
table{border-collapse:collapse}th,td{border-bottom:1px solid #ddd;padding:4px 8px;\
text-align:right;vertical-align:middle}th{background:#f4f4f4;position:sticky;top:0}\
td.l,th.l{text-align:left}tr.failed td{background:#fde8e8}td.err{text-align:left;\
color:#a00;max-width:40em;white-space:pre-wrap}img{display:block;width:256px;height:auto}\
.muted{color:#777}";

/// The page for `summary`.
pub fn page(summary: &Summary) -> String {
    let c = &summary.counts;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>Tangent batch: {} jobs</title><style>{STYLE}</style></head><body>\n\
         <h1>Tangent batch</h1>\n<p>{} jobs: {} done, {} skipped (finished before), \
         {} failed. Settings: {} (hash <code>{}</code>). Tangent {}.</p>\n\
         <p class=\"muted\">Sorted {}. Each measure reads copy → solved. The picture shows the \
         target wearing the copy (left) and the solved clip (right) at the copy's worst \
         penetration, penetrating arm vertices red. Machine-readable: \
         <a href=\"summary.json\">summary.json</a>.</p>\n",
        summary.rows.len(),
        summary.rows.len(),
        c.done,
        c.skipped,
        c.failed,
        escape(summary.settings.as_deref().unwrap_or("the defaults")),
        escape(&summary.settings_hash),
        escape(&summary.tangent),
        escape(&summary.order),
    );
    h.push_str(
        "<table>\n<tr><th>#</th><th class=\"l\">copy | solved</th><th class=\"l\">job</th>\
         <th class=\"l\">status</th><th>frames</th><th>penetration %</th><th>contact error</th>\
         <th>pose change °</th><th>jitter m/s²</th><th>foot skating cm/s</th>\
         <th>floating / sinking cm</th><th>fidelity of the copy ° (mean, p95)</th>\
         <th>seconds</th><th class=\"l\">files</th></tr>\n",
    );
    for (k, r) in summary.rows.iter().enumerate() {
        row(&mut h, k + 1, r);
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

fn row(h: &mut String, n: usize, r: &Row) {
    let status = match r.status {
        Status::Done => "done",
        Status::Skipped => "skipped",
        Status::Failed => "failed",
    };
    let picture = match &r.thumbnail {
        Some(t) => format!(
            "<a href=\"{0}\"><img src=\"{0}\" alt=\"{1}: copy and solved at frame {2}\" loading=\"lazy\"></a>",
            href(t),
            escape(&r.id),
            r.thumbnail_frame.map_or("–".into(), |f| f.to_string())
        ),
        None => String::new(),
    };
    let job = format!(
        "<b>{}</b><br><span class=\"muted\">{} → {}<br>from {}</span>",
        escape(&r.id),
        escape(&r.motion_file),
        escape(&r.target_file),
        escape(&r.source_file)
    );
    let _ = write!(
        h,
        "<tr class=\"{status}\"><td>{n}</td><td class=\"l\">{picture}</td><td class=\"l\">{job}</td>\
         <td class=\"l\">{status}</td>"
    );
    if r.status == Status::Failed {
        let _ = writeln!(
            h,
            "<td class=\"err\" colspan=\"10\">{}</td></tr>",
            escape(r.error.as_deref().unwrap_or("failed"))
        );
        return;
    }
    let floor = {
        let s = r.solved.as_ref();
        format!(
            "{} / {}",
            num(s.and_then(|m| m.floating_cm), 2),
            num(s.and_then(|m| m.sinking_cm), 2)
        )
    };
    let fidelity = r
        .copy
        .as_ref()
        .and_then(|m| m.fidelity.as_ref())
        .map_or("–".into(), |f| {
            let wrung = if f.wrung.is_empty() {
                String::new()
            } else {
                format!("<br>wrung: {}", escape(&f.wrung.join(", ")))
            };
            format!("{:.1}, {:.1}{wrung}", f.mean_deg, f.p95_deg)
        });
    let mut links = Vec::new();
    for (label, file) in [("GLB", &r.glb), ("report", &r.report)] {
        if let Some(f) = file {
            links.push(format!("<a href=\"{}\">{label}</a>", href(f)));
        }
    }
    let note = r.fell_back_to_copy.as_ref().map_or(String::new(), |w| {
        format!("<br><span class=\"muted\">the copy: {}</span>", escape(w))
    });
    let _ = writeln!(
        h,
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{floor}</td>\
         <td>{fidelity}</td><td>{}</td><td class=\"l\">{}{note}</td></tr>",
        r.frames.map_or("–".into(), |f| f.to_string()),
        penetration(r),
        pair(r, 3, |m| m.contact_error),
        num(r.solved.as_ref().and_then(|m| m.pose_change_deg), 1),
        pair(r, 2, |m| Some(m.jitter)),
        pair(r, 1, |m| m.foot_skating_cm_s),
        num(r.seconds, 1),
        links.join(" · "),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_escaped_and_links_encoded() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(href("walk__kid one.png"), "walk__kid%20one.png");
        assert_eq!(href("a\"b.png"), "a%22b.png");
    }
}
