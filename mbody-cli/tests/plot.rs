//! `mbody plot` run as a user runs it, on tables that `mbody sweep` wrote for several models:
//! every drawn case is read back from the page's SVG (its `data-` attributes, and its position
//! through the axis mapping that the tick lines give) and compared with the CSV row of that
//! case, read here with this file's own CSV reader; heat-map colours rise in luminance with the
//! value; the failures shown are the table's; bad input ends with exit 2 (or 1) and a message
//! that names the fault.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn model_file(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .join("models")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn mbody(args: &[&str], dir: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mbody binary runs")
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mbody-cli-plot")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8 output")
}

fn ok(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", text(&o.stderr));
    text(&o.stderr)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The records of a CSV text (RFC 4180 quoting).
fn csv(text: &str) -> Vec<Vec<String>> {
    let (mut out, mut row, mut cur, mut quoted) = (Vec::new(), Vec::new(), String::new(), false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => cur.push(c),
            (false, '"') => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut cur)),
            (false, '\n') => {
                row.push(std::mem::take(&mut cur));
                out.push(std::mem::take(&mut row));
            }
            (false, c) => cur.push(c),
        }
    }
    out
}

/// A sweep's table: the header and, per case index, its fields by header name.
struct Csv {
    header: Vec<String>,
    rows: BTreeMap<usize, BTreeMap<String, String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let records = csv(&read(path));
        let header = records[0].clone();
        let rows = records[1..]
            .iter()
            .map(|r| {
                (
                    r[0].parse().expect("a case index"),
                    header.iter().cloned().zip(r.iter().cloned()).collect(),
                )
            })
            .collect();
        Csv { header, rows }
    }

    /// The value of `column` (a header without its unit) at case `i`; `None` where empty.
    fn value(&self, i: usize, column: &str) -> Option<f64> {
        let key = self
            .header
            .iter()
            .find(|h| *h == column || h.starts_with(&format!("{column} [")))
            .unwrap_or_else(|| panic!("a column `{column}`"));
        let f = &self.rows[&i][key];
        (!f.is_empty()).then(|| f.parse().expect("a number"))
    }

    fn failed(&self) -> BTreeSet<usize> {
        self.rows
            .iter()
            .filter(|(_, r)| !r["error"].is_empty())
            .map(|(&i, _)| i)
            .collect()
    }
}

/// A drawn element: its tag, attributes, and the `data-` attributes of its groups.
struct Element {
    tag: String,
    attrs: BTreeMap<String, String>,
    data: BTreeMap<String, String>,
}

impl Element {
    fn num(&self, key: &str) -> f64 {
        self.attrs[key].parse().expect("a number")
    }

    fn data_num(&self, key: &str) -> f64 {
        self.data[key].parse().expect("a number")
    }

    fn case(&self) -> usize {
        self.data["case"].parse().expect("a case index")
    }
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

fn attributes(tag: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq]
            .rsplit(' ')
            .next()
            .unwrap_or_default()
            .to_string();
        let end = rest[eq + 2..].find('"').expect("a closing quote") + eq + 2;
        out.insert(name, unescape(&rest[eq + 2..end]));
        rest = &rest[end + 1..];
    }
    out
}

/// The elements of one SVG document.
fn elements(svg: &str) -> Vec<Element> {
    let mut stack = vec![BTreeMap::new()];
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("a closed tag") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with("/g") {
            stack.pop();
        } else if tag.starts_with("g ") {
            let mut data: BTreeMap<String, String> = stack.last().cloned().unwrap_or_default();
            for (k, v) in attributes(tag) {
                if let Some(k) = k.strip_prefix("data-") {
                    data.insert(k.to_string(), v);
                }
            }
            stack.push(data);
        } else if !tag.starts_with('/') {
            out.push(Element {
                tag: tag.split([' ', '/']).next().unwrap_or_default().to_string(),
                attrs: attributes(tag),
                data: stack.last().cloned().unwrap_or_default(),
            });
        }
    }
    assert_eq!(stack.len(), 1, "every group is closed");
    out
}

/// The SVG figures of a page, by the result column each shows.
fn figures(html: &str) -> BTreeMap<String, Vec<Element>> {
    html.split("<svg ")
        .skip(1)
        .map(|s| {
            let doc = &s[..s.find("</svg>").expect("a closed svg")];
            let els = elements(&format!("<svg {doc}"));
            let result = els
                .iter()
                .find_map(|e| e.data.get("result").cloned())
                .expect("a figure names its result");
            (result, els)
        })
        .collect()
}

/// Screen position to value, through the first and last tick lines with `key` that `pick`
/// keeps, and the plot's extent in value units per 0.01 px (the precision of the positions
/// written).
fn inverse(
    els: &[Element],
    key: &str,
    coord: &str,
    pick: impl Fn(&Element) -> bool,
) -> (impl Fn(f64) -> f64, f64) {
    let ticks: Vec<(f64, f64)> = els
        .iter()
        .filter(|e| e.tag == "line" && pick(e) && e.data.contains_key(key))
        .map(|e| (e.num(coord), e.data_num(key)))
        .collect();
    assert!(ticks.len() >= 2, "two {key} ticks");
    let ((p0, v0), (p1, v1)) = (ticks[0], ticks[ticks.len() - 1]);
    let per_px = ((v1 - v0) / (p1 - p0)).abs();
    (
        move |p| v0 + (p - p0) * (v1 - v0) / (p1 - p0),
        0.011 * per_px,
    )
}

/// The count of failed cases the page's table of cases shows.
fn failed_shown(html: &str) -> usize {
    let cell = "<td>failed</td><td class=\"num\">";
    let at = html.find(cell).expect("the count of failed cases") + cell.len();
    html[at..at + html[at..].find('<').unwrap()]
        .parse()
        .unwrap()
}

/// Relative luminance of `#rrggbb`.
fn luminance(hex: &str) -> f64 {
    let c: Vec<f64> = (0..3)
        .map(|j| {
            let v = f64::from(u8::from_str_radix(&hex[1 + 2 * j..3 + 2 * j], 16).unwrap()) / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        })
        .collect();
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// Checks a line plot or a scatter panel: each dot is its case's CSV value at its factor value
/// (the `data-` attributes exactly, the position to the written precision), failed cases are
/// the table's, and each case of the table is drawn once.
fn check_points(els: &[Element], table: &Csv, factor: &str, result: &str, panel: Option<&str>) {
    let pick =
        |e: &Element| panel.is_none_or(|p| e.data.get("panel").map(String::as_str) == Some(p));
    let (fx, tol_x) = inverse(els, "tick-x", "x1", pick);
    let (fy, tol_y) = inverse(els, "tick-y", "y1", pick);
    let mut drawn = BTreeSet::new();
    for e in els
        .iter()
        .filter(|e| pick(e) && e.data.contains_key("case"))
    {
        let i = e.case();
        let x = table.value(i, factor).expect("a factor value");
        assert_eq!(e.data_num("x"), x, "case {i}: its factor value");
        if e.tag == "circle" && e.data.contains_key("value") {
            let v = table.value(i, result).expect("a value");
            assert_eq!(e.data_num("value"), v, "case {i}: its value");
            assert!((fx(e.num("cx")) - x).abs() <= tol_x, "case {i}: x position");
            assert!((fy(e.num("cy")) - v).abs() <= tol_y, "case {i}: y position");
        }
        if e.data.contains_key("failed") {
            assert!(!table.rows[&i]["error"].is_empty(), "case {i} failed");
        } else if e.data.contains_key("missing") {
            assert!(table.rows[&i]["error"].is_empty() && table.value(i, result).is_none());
        }
        drawn.insert(i);
    }
    let failed: BTreeSet<usize> = els
        .iter()
        .filter(|e| pick(e) && e.data.contains_key("failed"))
        .map(Element::case)
        .collect();
    assert_eq!(failed, table.failed(), "the failed cases drawn");
    assert_eq!(drawn.len(), table.rows.len(), "every case drawn once");
}

#[test]
fn a_one_factor_grid_is_lines_through_the_table() {
    let dir = scratch("lines");
    let model = model_file("quarter_car.mbd");
    let args = [
        "sweep",
        &model,
        "--vary",
        "k_s=-1e4:6e4:15",
        "--out",
        "s.csv",
    ];
    ok(&mbody(&args, &dir));
    let said = ok(&mbody(&["plot", "s.csv", "--png", "pictures"], &dir));
    assert!(
        said.contains("4 line plots of 15 cases (3 failed) in s.html"),
        "{said}"
    );
    let table = Csv::read(&dir.join("s.csv"));
    assert_eq!(table.failed().len(), 3, "k_s < 0 and k_s = 0 fail");
    let html = read(&dir.join("s.html"));
    assert_eq!(failed_shown(&html), 3);
    assert!(html.contains("Line plots of each result against k_s."));
    // The failed cases are listed with their factor values and errors, as the table has them.
    for i in table.failed() {
        let row = &table.rows[&i];
        let error = row["error"]
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
            .replace('\'', "&#39;");
        let listed = format!(
            "<tr><td class=\"num\">{i}</td><td class=\"num\">{}</td><td>{error}</td></tr>",
            row["k_s [N/m]"]
        );
        assert!(html.contains(&listed), "{listed}");
    }
    let figs = figures(&html);
    let names: Vec<&str> = figs.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        ["mode_1_hz", "mode_1_zeta", "mode_2_hz", "mode_2_zeta"]
    );
    for (result, els) in &figs {
        check_points(els, &table, "k_s", result, None);
        // The line joins the 12 cases that ran, in one run after the failures: its points are
        // the values in order of k_s.
        let lines: Vec<&Element> = els.iter().filter(|e| e.tag == "polyline").collect();
        assert_eq!(lines.len(), 1, "{result}");
        let (fx, tol_x) = inverse(els, "tick-x", "x1", |_| true);
        let (fy, tol_y) = inverse(els, "tick-y", "y1", |_| true);
        let points: Vec<(f64, f64)> = lines[0].attrs["points"]
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (fx(x.parse().unwrap()), fy(y.parse().unwrap()))
            })
            .collect();
        let ran: Vec<usize> = (3..15).collect();
        assert_eq!(points.len(), ran.len());
        for (p, &i) in points.iter().zip(&ran) {
            assert!((p.0 - table.value(i, "k_s").unwrap()).abs() <= tol_x);
            assert!((p.1 - table.value(i, result).unwrap()).abs() <= tol_y);
        }
        let png = std::fs::read(dir.join("pictures").join(format!("{result}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}

#[test]
fn a_two_factor_grid_is_a_heat_map_in_value_order() {
    let dir = scratch("heat");
    let model = model_file("half_car.mbd");
    let args = [
        "sweep",
        &model,
        "--vary",
        "m=800:1800:4",
        "--vary",
        "k_f=-1e4:5e4:5",
        "--out",
        "h.csv",
    ];
    ok(&mbody(&args, &dir));
    ok(&mbody(&["plot", "h.csv", "--out", "page/h.html"], &dir));
    let table = Csv::read(&dir.join("h.csv"));
    let failed = table.failed();
    assert!(!failed.is_empty() && failed.len() < 20, "{failed:?}");
    let html = read(&dir.join("page/h.html"));
    assert_eq!(failed_shown(&html), failed.len());
    assert!(html.contains("A full-factorial grid of 4 × 5 levels (20 cases)"));
    for (result, els) in &figures(&html) {
        let (fx, tol_x) = inverse(els, "tick-x", "x1", |_| true);
        let (fy, tol_y) = inverse(els, "tick-y", "y1", |_| true);
        let cells: Vec<&Element> = els
            .iter()
            .filter(|e| e.tag == "rect" && e.data.contains_key("case"))
            .collect();
        assert_eq!(cells.len(), 20, "{result}");
        let mut coloured = Vec::new();
        for c in &cells {
            let i = c.case();
            let (m, k) = (table.value(i, "m").unwrap(), table.value(i, "k_f").unwrap());
            // The cell is centred on its levels.
            assert!((fx(c.num("x") + c.num("width") / 2.0) - m).abs() <= 2.0 * tol_x);
            assert!((fy(c.num("y") + c.num("height") / 2.0) - k).abs() <= 2.0 * tol_y);
            assert_eq!(c.data.contains_key("failed"), failed.contains(&i));
            if let Some(v) = table.value(i, result).filter(|_| !failed.contains(&i)) {
                assert_eq!(c.data_num("value"), v);
                coloured.push((v, luminance(&c.attrs["fill"])));
            }
        }
        coloured.sort_by(|a, b| a.0.total_cmp(&b.0));
        let span = coloured.last().unwrap().0 - coloured[0].0;
        for a in &coloured {
            for b in &coloured {
                if b.0 - a.0 > 0.01 * span {
                    assert!(b.1 > a.1, "{result}: {} is lighter than {}", b.0, a.0);
                }
            }
        }
        // The colour bar runs from the smallest value at its bottom to the largest at its top.
        let bar: Vec<&Element> = els
            .iter()
            .filter(|e| e.tag == "rect" && e.attrs["stroke"] == "#444" && e.attrs["fill"] == "none")
            .collect();
        let frame = bar.last().expect("the bar's outline");
        let (fc, tol_c) = inverse(els, "tick-colour", "y1", |_| true);
        let (top, bottom) = (frame.num("y"), frame.num("y") + frame.num("height"));
        assert!(
            (fc(top) - coloured.last().unwrap().0).abs() <= 2.0 * tol_c,
            "{result}"
        );
        assert!(
            (fc(bottom) - coloured[0].0).abs() <= 2.0 * tol_c,
            "{result}"
        );
    }
}

#[test]
fn samples_and_grids_of_three_factors_are_scatter_panels() {
    let dir = scratch("scatter");
    let bike = model_file("mudbike.mbd");
    let args = [
        "sweep",
        &bike,
        "--pin",
        "th_tF",
        "--vary",
        "k_sus=5e4:2e5",
        "--vary",
        "c_sus=2e3:8e3",
        "--sampling",
        "sobol",
        "--cases",
        "32",
        "--seed",
        "3",
        "--out",
        "bike.csv",
    ];
    ok(&mbody(&args, &dir));
    let said = ok(&mbody(
        &["plot", "bike.csv", "--results", "mode_1_hz,mode_2_zeta"],
        &dir,
    ));
    assert!(
        said.contains("2 scatter plots of 32 cases (0 failed)"),
        "{said}"
    );
    let table = Csv::read(&dir.join("bike.csv"));
    let html = read(&dir.join("bike.html"));
    assert!(html.contains("32 cases of the scrambled Sobol sequence, seed 3"));
    let figs = figures(&html);
    assert_eq!(
        figs.keys().collect::<Vec<_>>(),
        ["mode_1_hz", "mode_2_zeta"]
    );
    for (result, els) in &figs {
        for f in ["k_sus", "c_sus"] {
            check_points(els, &table, f, result, Some(f));
        }
    }
    let four = model_file("four_bar.mbd");
    let args = [
        "sweep",
        &four,
        "--vary",
        "a=0.05:0.3:3",
        "--vary",
        "b=0.3:0.4:3",
        "--vary",
        "d=0.2:0.5:2",
        "--out",
        "fb.csv",
    ];
    ok(&mbody(&args, &dir));
    ok(&mbody(&["plot", "fb.csv"], &dir));
    let table = Csv::read(&dir.join("fb.csv"));
    let html = read(&dir.join("fb.html"));
    assert_eq!(failed_shown(&html), table.failed().len());
    assert!(html.contains("Scatter plots of each result against each factor."));
    // The four-bar has one degree of freedom: the columns of modes 2 and 3 are empty in every
    // row, and the page plots the others and says so.
    let empty: Vec<&str> = ["mode_2_hz", "mode_2_zeta", "mode_3_hz", "mode_3_zeta"]
        .into_iter()
        .filter(|c| table.rows.keys().all(|&i| table.value(i, c).is_none()))
        .collect();
    assert_eq!(empty.len(), 4);
    assert!(html.contains(&format!("No case has a value in {}", empty.join(", "))));
    let figs = figures(&html);
    assert_eq!(
        figs.keys().collect::<Vec<_>>(),
        ["mode_1_hz", "mode_1_zeta"]
    );
    for (result, els) in &figs {
        for f in ["a", "b", "d"] {
            check_points(els, &table, f, result, Some(f));
        }
    }
}

#[test]
fn a_merged_table_plots_as_one_run_and_a_shard_shows_its_part() {
    let dir = scratch("merge");
    let model = model_file("two_mass_chain.mbd");
    let design = ["--vary", "k=100:900:5", "--vary", "m=-1:3:3"];
    let run = |extra: &[&str]| {
        let mut a = vec!["sweep", model.as_str()];
        a.extend(design);
        a.extend(extra);
        ok(&mbody(&a, &dir));
    };
    run(&["--out", "all.csv"]);
    run(&["--shard", "0/2", "--out", "p0.csv"]);
    run(&["--shard", "1/2", "--out", "p1.csv"]);
    ok(&mbody(
        &[
            "sweep",
            "--merge",
            "p1.csv",
            "p0.csv",
            "--out",
            "merged.csv",
        ],
        &dir,
    ));
    ok(&mbody(&["plot", "all.csv"], &dir));
    ok(&mbody(&["plot", "merged.csv"], &dir));
    assert_eq!(read(&dir.join("all.html")), read(&dir.join("merged.html")));
    let table = Csv::read(&dir.join("all.csv"));
    assert_eq!(table.failed().len(), 5, "m = -1 fails at each k");
    ok(&mbody(&["plot", "p0.csv"], &dir));
    let html = read(&dir.join("p0.html"));
    let part = Csv::read(&dir.join("p0.csv"));
    assert!(html.contains(&format!(
        "The table holds {} of the design&#39;s 15 cases",
        part.rows.len()
    )));
    for els in figures(&html).values() {
        let cells = els
            .iter()
            .filter(|e| e.tag == "rect" && e.data.contains_key("case"))
            .count();
        assert_eq!(cells, part.rows.len());
    }
}

#[test]
fn bad_input_is_named() {
    let dir = scratch("bad");
    let model = model_file("quarter_car.mbd");
    ok(&mbody(
        &["sweep", &model, "--vary", "k_s=1e4:3e4:3", "--out", "s.csv"],
        &dir,
    ));
    let fails = |args: &[&str], code: i32, says: &[&str]| {
        let o = mbody(args, &dir);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        for s in says {
            assert!(err.contains(s), "{args:?}: `{s}` not in {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    };
    fails(&["plot"], 2, &["no table given"]);
    fails(&["plot", "s.csv", "t.csv"], 2, &["one table at a time"]);
    fails(
        &["plot", "s.csv", "--colour"],
        2,
        &["unknown option `--colour`", "--results"],
    );
    fails(&["plot", "s.csv", "--out"], 2, &["--out needs"]);
    fails(
        &["plot", "s.csv", "--results", ","],
        2,
        &["--results needs at least one"],
    );
    fails(
        &["plot", "s.csv", "--results", "mode_1_hz,a_w"],
        2,
        &[
            "no result column `a_w`",
            "mode_1_hz, mode_1_zeta, mode_2_hz, mode_2_zeta",
        ],
    );
    fails(
        &["plot", "missing.csv"],
        2,
        &["missing.csv.json", "mbody sweep --out"],
    );
    fails(&["plot", &model], 2, &["quarter_car.mbd.json"]);
    std::fs::copy(dir.join("s.csv"), dir.join("bare.csv")).unwrap();
    fails(&["plot", "bare.csv"], 2, &["bare.csv.json"]);
    std::fs::write(dir.join("other.csv"), "a,b\n1,2\n").unwrap();
    std::fs::write(dir.join("other.csv.json"), "{\"rows\": 2}").unwrap();
    fails(
        &["plot", "other.csv"],
        2,
        &["not the description of a sweep's table"],
    );
    std::fs::write(dir.join("broken.csv.json"), "{").unwrap();
    std::fs::write(dir.join("broken.csv"), "").unwrap();
    fails(
        &["plot", "broken.csv"],
        2,
        &["broken.csv.json` is not JSON"],
    );
    let sidecar = read(&dir.join("s.csv.json"));
    let table = read(&dir.join("s.csv"));
    std::fs::write(dir.join("cut.csv.json"), &sidecar).unwrap();
    std::fs::write(
        dir.join("cut.csv"),
        table.replacen(",,", ",", 1).replace("\n1,", "\n1,x,"),
    )
    .unwrap();
    fails(&["plot", "cut.csv"], 2, &["cut.csv"]);
    std::fs::write(dir.join("word.csv.json"), &sidecar).unwrap();
    let mut rows: Vec<String> = table.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = rows[2].split(',').map(str::to_string).collect();
    fields[3] = "fast".into();
    rows[2] = fields.join(",");
    std::fs::write(dir.join("word.csv"), rows.join("\n") + "\n").unwrap();
    fails(
        &["plot", "word.csv"],
        2,
        &["`fast` in the column `mode_1_hz` is not a number", "case 1"],
    );
    fails(
        &["plot", "s.csv", "--out", "s.csv"],
        2,
        &["would overwrite the table"],
    );
    ok(&mbody(
        &[
            "sweep",
            &model,
            "--vary",
            "m_s=-300:-100:3",
            "--out",
            "dead.csv",
        ],
        &dir,
    ));
    fails(
        &["plot", "dead.csv"],
        1,
        &[
            "no result column holds a number: 3 of the table's 3 cases failed",
            "m_s",
        ],
    );
    std::fs::create_dir_all(dir.join("blocked")).unwrap();
    fails(
        &["plot", "s.csv", "--out", "blocked"],
        1,
        &["cannot write", "blocked"],
    );
    let help = mbody(&["plot", "--help"], &dir);
    assert_eq!(help.status.code(), Some(0));
    assert!(text(&help.stdout).contains("usage: mbody plot TABLE.csv"));
}
