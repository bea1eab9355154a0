//! The `mesh-fire` binary against its contract (`docs/cli.md`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/meshes")
}

fn mesh_fire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mesh-fire"))
        .args(args)
        .output()
        .expect("run mesh-fire")
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("output written"))
        .expect("valid JSON")
}

fn as_vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("array");
    assert_eq!(a.len(), 3);
    [0, 1, 2].map(|i| a[i].as_f64().expect("number"))
}

/// Checks the `end` object: face, barycentrics summing to 1, unit direction.
fn check_end(end: &Value) {
    assert!(end["face"].as_u64().is_some());
    let b = as_vec3(&end["bary"]);
    assert!(
        (b.iter().sum::<f64>() - 1.0).abs() < 1e-5 && b.iter().all(|&x| (0.0..=1.0).contains(&x))
    );
    let d = as_vec3(&end["dir"]);
    assert!((d.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-5);
}

#[test]
fn single_trace_json_shape_for_every_format() {
    let dir = tempfile::tempdir().unwrap();
    for (file, from) in [
        ("icosphere.obj", "point:0.3,0.9,0.1"),
        ("terrain.ply", "face:100:1,2,3"),
        ("crate.glb", "vertex:10"),
    ] {
        let out = dir.path().join(format!("{file}.json"));
        let mesh = assets().join(file);
        let o = mesh_fire(&[
            "trace",
            mesh.to_str().unwrap(),
            "--from",
            from,
            "--dir=-1,0.2,0.5",
            "--length",
            "1.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let j = read_json(&out);
        let points = j["points"].as_array().unwrap();
        let faces = j["faces"].as_array().unwrap();
        assert!(points.len() >= 2);
        assert_eq!(faces.len(), points.len() - 1);
        let stopped = j["stopped_at_boundary"].as_bool().unwrap();
        let length = j["length"].as_f64().unwrap();
        if !stopped {
            assert!((length - 1.5).abs() < 1e-5, "{file}: length {length}");
        }
        // The polyline's length is the traced arc length.
        let poly: f64 = points
            .windows(2)
            .map(|w| {
                let (a, b) = (as_vec3(&w[0]), as_vec3(&w[1]));
                (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
            })
            .sum();
        assert!(
            (poly - length).abs() < 1e-4,
            "{file}: polyline {poly} vs {length}"
        );
        check_end(&j["end"]);
        assert_eq!(j["end"]["face"], *faces.last().unwrap());
    }
}

#[test]
fn boundary_stop_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.json");
    let mesh = assets().join("terrain.ply");
    let o = mesh_fire(&[
        "trace",
        mesh.to_str().unwrap(),
        "--from",
        "point:0,0,0",
        "--dir",
        "1,0,0",
        "--length",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let j = read_json(&out);
    assert_eq!(j["stopped_at_boundary"], true);
    assert!(j["length"].as_f64().unwrap() < 100.0);
}

#[test]
fn batch_traces_and_threads_agree() {
    let dir = tempfile::tempdir().unwrap();
    let starts: Vec<Value> = (0..200)
        .map(|i| {
            serde_json::json!({
                "face": (i * 7) % 1280,
                "bary": [0.2, 0.3, 0.5],
                "dir": [((i as f64) * 0.7).cos(), 0.3, ((i as f64) * 0.7).sin()],
                "length": 0.5 + (i % 5) as f64,
            })
        })
        .collect();
    let starts_path = dir.path().join("starts.json");
    std::fs::write(&starts_path, serde_json::to_string(&starts).unwrap()).unwrap();
    let mesh = assets().join("icosphere.obj");
    let mut results = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("batch{threads}.json"));
        let o = mesh_fire(&[
            "trace",
            mesh.to_str().unwrap(),
            "--batch",
            starts_path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--timings",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j = read_json(&out);
        assert_eq!(j["threads"].as_u64().unwrap().to_string(), threads);
        assert!(j["wall_seconds"].as_f64().unwrap() >= 0.0);
        let traces = j["traces"].as_array().unwrap();
        assert_eq!(traces.len(), 200);
        for (t, s) in traces.iter().zip(&starts) {
            check_end(&t["end"]);
            assert_eq!(t["stopped_at_boundary"], false);
            assert!((t["length"].as_f64().unwrap() - s["length"].as_f64().unwrap()).abs() < 1e-4);
            assert!(t["crossings"].as_u64().unwrap() > 0);
        }
        results.push(j["traces"].clone());
    }
    assert_eq!(
        results[0], results[1],
        "thread count must not change results"
    );
}

/// Asserts a failed run: non-zero exit, exactly one `mesh-fire: error:` line, no output.
fn assert_clean_error(args: &[&str], out: &Path, what: &str) {
    let o = mesh_fire(args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{what}: should fail");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{what}: stderr {stderr:?}");
    assert!(
        lines[0].starts_with("mesh-fire: error: "),
        "{what}: {stderr:?}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{what}: {stderr:?}"
    );
    assert!(!out.exists(), "{what}: output file written");
}

#[test]
fn invalid_input_fails_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, content: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, content).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let glb = std::fs::read(assets().join("crate.glb")).unwrap();
    let ply = std::fs::read(assets().join("terrain.ply")).unwrap();
    let cases = [
        (
            "missing file",
            d.join("nope.obj").to_str().unwrap().to_owned(),
        ),
        ("empty obj", write("empty.obj", b"")),
        ("empty ply", write("empty.ply", b"")),
        ("empty glb", write("empty.glb", b"")),
        (
            "garbage obj",
            write("garbage.obj", &[0xff, 0xfe, 0x00, 0x13, 0x37]),
        ),
        (
            "garbage glb",
            write("garbage.glb", b"glTF\x02\x00\x00\x00garbage"),
        ),
        (
            "garbage ply",
            write("garbage.ply", b"ply\nformat banana 1.0\n"),
        ),
        ("truncated glb", write("trunc.glb", &glb[..glb.len() / 2])),
        ("truncated ply", write("trunc.ply", &ply[..ply.len() / 2])),
        (
            "nan coordinate",
            write("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
        ),
        (
            "inf coordinate",
            write("inf.obj", b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"),
        ),
        (
            "bad index",
            write("idx.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
        ),
        (
            "no faces",
            write("nofaces.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
        ),
        ("unknown format", write("mesh.xyz", b"hello")),
        (
            "only degenerate faces",
            write("line.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
        ),
    ];
    let out = d.join("out.json");
    let out_s = out.to_str().unwrap();
    for (what, mesh) in &cases {
        let args = [
            "trace",
            mesh,
            "--from",
            "point:0,0,0",
            "--dir",
            "1,0,0",
            "--length",
            "1",
            "--out",
            out_s,
        ];
        assert_clean_error(&args, &out, what);
    }
    let good = assets().join("icosphere.obj");
    let good = good.to_str().unwrap();
    for (what, from, dir, length) in [
        ("vertex out of range", "vertex:99999", "1,0,0", "1"),
        ("face out of range", "face:99999:1,1,1", "1,0,0", "1"),
        ("negative barycentric", "face:0:1,-1,1", "1,0,0", "1"),
        ("garbage spec", "banana", "1,0,0", "1"),
        ("nan point", "point:nan,0,0", "1,0,0", "1"),
        ("bad dir", "point:1,0,0", "1,0", "1"),
        ("nan dir", "point:1,0,0", "nan,0,0", "1"),
        ("negative length", "point:1,0,0", "0,1,0", "-1"),
        ("nan length", "point:1,0,0", "0,1,0", "nan"),
    ] {
        let args = [
            "trace", good, "--from", from, "--dir", dir, "--length", length, "--out", out_s,
        ];
        assert_clean_error(&args, &out, what);
    }
    let cube = assets().join("crate.glb");
    let args = [
        "trace",
        cube.to_str().unwrap(),
        "--from",
        "point:0.6,0.1,0.1",
        "--dir",
        "1,0,0",
        "--length",
        "1",
        "--out",
        out_s,
    ];
    assert_clean_error(&args, &out, "direction along the normal");
    assert_clean_error(&["trace", good, "--out", out_s], &out, "missing --from");
    assert_clean_error(&["trace", good], &out, "missing --out");
    assert_clean_error(&[], &out, "no subcommand");
    assert_clean_error(&["burnish"], &out, "unknown subcommand");
    let starts = write("bad_starts.json", b"[{\"face\": 0, \"bary\": [1, 0]}]");
    assert_clean_error(
        &["trace", good, "--batch", &starts, "--out", out_s],
        &out,
        "bad batch file",
    );
    let starts = write(
        "bad_face.json",
        b"[{\"face\": 123456, \"bary\": [1, 0, 0], \"dir\": [1, 0, 0], \"length\": 1}]",
    );
    assert_clean_error(
        &["trace", good, "--batch", &starts, "--out", out_s],
        &out,
        "bad batch face",
    );
    let starts = write("ok.json", b"[]");
    assert_clean_error(
        &[
            "trace",
            good,
            "--batch",
            &starts,
            "--out",
            out_s,
            "--threads",
            "0",
        ],
        &out,
        "zero threads",
    );
    let unwritable = d.join("no/such/dir/out.json");
    assert_clean_error(
        &[
            "trace",
            good,
            "--from",
            "vertex:0",
            "--dir",
            "1,0,0",
            "--length",
            "1",
            "--out",
            unwritable.to_str().unwrap(),
        ],
        &unwritable,
        "unwritable output",
    );
}

#[test]
fn ugly_meshes_run_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    // Three faces on edge 1-2 (non-manifold), a degenerate face, an unused vertex, a
    // duplicated vertex (7 = 1).
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 5 5 5\nv 2 0 0\nv 1 0 0\n\
f 1 2 3\nf 2 1 4\nf 1 8 5\nf 1 2 7\n";
    let mesh = dir.path().join("ugly.obj");
    std::fs::write(&mesh, obj).unwrap();
    let out = dir.path().join("out.json");
    let o = mesh_fire(&[
        "trace",
        mesh.to_str().unwrap(),
        "--from",
        "face:0:1,1,1",
        "--dir",
        "1,-1,0",
        "--length",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.starts_with("mesh-fire: warning: "), "{stderr}");
    assert!(
        stderr.contains("non-manifold") && stderr.contains("degenerate"),
        "{stderr}"
    );
    let j = read_json(&out);
    // Toward the non-manifold edge 0-1: it acts as a boundary.
    assert_eq!(j["stopped_at_boundary"], true);
}

/// A flat grid as OBJ text: (n+1)² vertices in [-1, 1]², then one unreferenced vertex.
fn grid_obj(n: usize) -> String {
    let mut s = String::new();
    for k in 0..=n {
        for i in 0..=n {
            let (x, z) = (
                2.0 * i as f64 / n as f64 - 1.0,
                2.0 * k as f64 / n as f64 - 1.0,
            );
            s += &format!("v {x} 0 {z}\n");
        }
    }
    s += "v 50 50 50\n";
    for k in 0..n {
        for i in 0..n {
            let a = k * (n + 1) + i + 1;
            let (b, c, d) = (a + 1, a + n + 2, a + n + 1);
            s += &format!("f {a} {d} {c} {b}\n");
        }
    }
    s
}

fn burn_args<'a>(mesh: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["burn", mesh, "--out", out];
    args.extend_from_slice(extra);
    args
}

#[test]
fn burn_json_shape_ids_and_distances() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("grid.obj");
    std::fs::write(&mesh, grid_obj(40)).unwrap();
    let out = dir.path().join("burn.json");
    let (mesh_s, out_s) = (mesh.to_str().unwrap(), out.to_str().unwrap());
    // Vertex 0 is the corner (-1, -1); 1680 is (1, 1): two fronts from opposite corners.
    let o = mesh_fire(&burn_args(
        mesh_s,
        out_s,
        &[
            "--ignite",
            "vertex:0",
            "--ignite",
            "point:1,0,1",
            "--speed",
            "2",
            "--timings",
        ],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = read_json(&out);
    let arrival = j["arrival_time"].as_array().unwrap();
    let front = j["front_id"].as_array().unwrap();
    assert_eq!(arrival.len(), 41 * 41 + 1);
    assert_eq!(front.len(), arrival.len());
    assert_eq!(j["fronts"], 2);
    // The unreferenced vertex reports null.
    assert!(arrival[41 * 41].is_null() && front[41 * 41].is_null());
    assert_eq!(arrival[0].as_f64().unwrap(), 0.0);
    assert_eq!(front[0], 0);
    assert_eq!(front[41 * 41 - 1], 1);
    let stats = &j["stats"];
    assert!(stats["steps"].as_u64().unwrap() > 0 && stats["max_samples"].as_u64().unwrap() >= 8);
    assert!(
        stats["sim_seconds"].as_f64().unwrap() > 0.0
            && stats["wall_seconds"].as_f64().unwrap() >= 0.0
    );
    // Arrival = distance to the nearer corner / speed, and the id is that corner's.
    let mut worst: f64 = 0.0;
    let mut wrong = 0;
    for k in 0..=40 {
        for i in 0..=40 {
            let v = k * 41 + i;
            let (x, z) = (i as f64 / 20.0 - 1.0, k as f64 / 20.0 - 1.0);
            let (d0, d1) = (
                ((x + 1.0).powi(2) + (z + 1.0).powi(2)).sqrt(),
                ((x - 1.0).powi(2) + (z - 1.0).powi(2)).sqrt(),
            );
            if d0.min(d1) < 0.2 {
                continue;
            }
            let t = arrival[v].as_f64().expect("every vertex burns");
            worst = worst.max((t - d0.min(d1) / 2.0).abs());
            let nearest = if d0 < d1 { 0 } else { 1 };
            if (d0 - d1).abs() > 0.1 && front[v] != nearest {
                wrong += 1;
            }
        }
    }
    assert!(worst < 0.03 * 1.42 / 2.0, "worst arrival error {worst}");
    assert_eq!(wrong, 0);
    // Welded twins report the shared value (the crate's sides share edge vertices).
    let out2 = dir.path().join("crate.json");
    let glb = assets().join("crate.glb");
    let o = mesh_fire(&burn_args(
        glb.to_str().unwrap(),
        out2.to_str().unwrap(),
        &["--ignite", "vertex:3"],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = read_json(&out2);
    assert_eq!(j["arrival_time"].as_array().unwrap().len(), 6 * 49);
}

#[test]
fn burn_until_stops_at_that_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("burn.json");
    let mesh = assets().join("icosphere.obj");
    let o = mesh_fire(&burn_args(
        mesh.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--ignite", "vertex:0", "--until", "0.5"],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = read_json(&out);
    let sim = j["stats"]["sim_seconds"].as_f64().unwrap();
    assert!((sim - 0.5).abs() < 0.05, "sim_seconds {sim}");
    let arrival = j["arrival_time"].as_array().unwrap();
    assert!(
        arrival.iter().any(Value::is_null),
        "the fire was stopped early"
    );
    assert!(
        arrival
            .iter()
            .filter_map(Value::as_f64)
            .all(|t| t <= sim + 1e-6)
    );
}

#[test]
fn burn_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    let out_s = out.to_str().unwrap();
    let mesh = assets().join("icosphere.obj");
    let m = mesh.to_str().unwrap();
    for (what, extra) in [
        ("no ignite", vec![]),
        ("bad spec", vec!["--ignite", "vertex:x"]),
        ("vertex out of range", vec!["--ignite", "vertex:100000"]),
        (
            "same ground twice",
            vec!["--ignite", "vertex:4", "--ignite", "vertex:4"],
        ),
        (
            "zero threads",
            vec!["--ignite", "vertex:4", "--threads", "0"],
        ),
        ("negative until", vec!["--ignite", "vertex:4", "--until=-1"]),
        ("negative speed", vec!["--ignite", "vertex:4", "--speed=-1"]),
        ("zero dt", vec!["--ignite", "vertex:4", "--dt", "0"]),
        (
            "nan wind",
            vec!["--ignite", "vertex:4", "--wind", "nan,0,0"],
        ),
        (
            "negative turbulence",
            vec!["--ignite", "vertex:4", "--turbulence=-1"],
        ),
    ] {
        assert_clean_error(&burn_args(m, out_s, &extra), &out, what);
    }
}

#[test]
fn burn_with_turbulence_depends_on_the_wind_seed() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = assets().join("terrain.ply");
    let run = |seed: &str, name: &str| {
        let out = dir.path().join(name);
        let o = mesh_fire(&burn_args(
            mesh.to_str().unwrap(),
            out.to_str().unwrap(),
            &[
                "--ignite",
                "point:0,0,0",
                "--turbulence",
                "1.5",
                "--wind-seed",
                seed,
            ],
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read_json(&out)["arrival_time"].clone()
    };
    let (a, b, c) = (run("1", "a.json"), run("1", "b.json"), run("2", "c.json"));
    assert_eq!(a, b, "same seed, same fire");
    assert_ne!(a, c, "another seed, another fire");
    assert!(
        a.as_array().unwrap().iter().all(|t| t.is_number()),
        "everything burns"
    );
}

#[test]
fn burn_with_flames_lights_an_overhang() {
    let dir = tempfile::tempdir().unwrap();
    // Two unit plates, the upper one 0.5 above the lower (two separate components).
    let mut obj = String::new();
    for level in [0.0, 0.5] {
        for k in 0..=10 {
            for i in 0..=10 {
                obj += &format!(
                    "v {} {level} {}\n",
                    i as f64 / 10.0 - 0.5,
                    k as f64 / 10.0 - 0.5
                );
            }
        }
    }
    for base in [0, 121] {
        for k in 0..10 {
            for i in 0..10 {
                let a = base + k * 11 + i + 1;
                obj += &format!("f {} {} {} {}\n", a, a + 11, a + 12, a + 1);
            }
        }
    }
    let mesh = dir.path().join("plates.obj");
    std::fs::write(&mesh, obj).unwrap();
    let run = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut args = vec!["--ignite", "point:0,0,0", "--wind", "0,1,0", "--until", "4"];
        args.extend_from_slice(extra);
        let o = mesh_fire(&burn_args(
            mesh.to_str().unwrap(),
            out.to_str().unwrap(),
            &args,
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read_json(&out)
    };
    let calm = run(&[], "no_flames.json");
    assert_eq!(calm["fronts"], 1);
    assert!(
        calm["arrival_time"].as_array().unwrap()[121..]
            .iter()
            .all(Value::is_null),
        "upper plate untouched"
    );
    let lit = run(&["--flames"], "flames.json");
    assert!(lit["fronts"].as_u64().unwrap() >= 2, "{}", lit["fronts"]);
    let upper = &lit["front_id"].as_array().unwrap()[121..];
    assert!(
        upper.iter().any(|f| f.as_u64().is_some_and(|id| id >= 1)),
        "a new front burnt the upper plate"
    );
    assert_eq!(
        lit["front_id"][60], 0,
        "the lower plate is the first front's"
    );
}

/// Fuzzing found it (load_bytes): a GLB whose mesh names an accessor that does not exist
/// makes the gltf crate's own validation index out of bounds (gltf-json 1.4.1,
/// `mesh.rs:151`). The loader turns that panic into an error.
#[test]
fn a_glb_naming_a_missing_accessor_is_an_error() {
    let bytes = include_bytes!("data/gltf_accessor_out_of_range.bin");
    let result = mesh_fire_cli::load::parse_bytes(bytes);
    assert!(result.is_err(), "{result:?}");
}

/// Without `--timings` two identical runs write identical files, whatever the thread count.
#[test]
fn outputs_are_deterministic_without_timings() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("grid.obj");
    std::fs::write(&mesh, grid_obj(20)).unwrap();
    let mut files = Vec::new();
    for (k, threads) in ["1", "2", "2"].iter().enumerate() {
        let out = dir.path().join(format!("burn{k}.json"));
        let o = mesh_fire(&burn_args(
            mesh.to_str().unwrap(),
            out.to_str().unwrap(),
            &["--ignite", "vertex:0", "--threads", threads],
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(!text.contains("wall_seconds"));
        // Written whole, then renamed: no partial file is left beside it.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(
            names
                .iter()
                .all(|n| !n.to_string_lossy().ends_with(".partial")),
            "{names:?}"
        );
        files.push(text);
    }
    assert!(files.windows(2).all(|w| w[0] == w[1]));
}

/// `--out -` writes the same JSON to standard output, one line, and no file.
#[test]
fn out_dash_writes_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("grid.obj");
    std::fs::write(&mesh, grid_obj(8)).unwrap();
    let (mesh, file) = (mesh.to_str().unwrap(), dir.path().join("burn.json"));
    let to_file = mesh_fire(&burn_args(
        mesh,
        file.to_str().unwrap(),
        &["--ignite", "vertex:0"],
    ));
    assert!(to_file.status.success());
    let to_stdout = mesh_fire(&burn_args(mesh, "-", &["--ignite", "vertex:0"]));
    assert!(
        to_stdout.status.success(),
        "{}",
        String::from_utf8_lossy(&to_stdout.stderr)
    );
    let printed = String::from_utf8(to_stdout.stdout).unwrap();
    assert_eq!(printed, std::fs::read_to_string(&file).unwrap() + "\n");
    // (The tool runs in this test's directory: no file named `-` there.)
    assert!(!Path::new("-").exists() && !Path::new("-.partial").exists());
}

/// Usage errors exit 2 (clap's and ours alike), bad input exits 1, and an error says its
/// cause once.
#[test]
fn usage_errors_exit_2_and_causes_are_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    let (good, out_s) = (assets().join("icosphere.obj"), out.to_str().unwrap());
    let good = good.to_str().unwrap();
    for args in [
        vec!["trace", good, "--out", out_s],
        vec!["trace", good],
        vec!["burnish"],
        vec![],
    ] {
        assert_eq!(mesh_fire(&args).status.code(), Some(2), "{args:?}");
    }
    let missing = dir.path().join("nope.obj");
    let o = mesh_fire(&[
        "burn",
        missing.to_str().unwrap(),
        "--ignite",
        "vertex:0",
        "--out",
        out_s,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let cause = std::io::Error::from(std::io::ErrorKind::NotFound).to_string();
    assert_eq!(
        stderr.matches("(os error").count(),
        1,
        "{stderr:?} ({cause})"
    );
}

/// Progress goes to a terminal only: a burn whose stderr is piped (a script, CI) prints
/// nothing there, with or without `--quiet`; through the library, every step is reported,
/// in order, up to the run's end.
#[test]
fn progress_is_for_terminals_and_reports_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("burn.json");
    let mesh = assets().join("icosphere.obj");
    for quiet in [false, true] {
        let mut args = vec![
            "burn",
            mesh.to_str().unwrap(),
            "--ignite",
            "vertex:0",
            "--out",
            out.to_str().unwrap(),
        ];
        if quiet {
            args.push("--quiet");
        }
        let o = mesh_fire(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            o.stderr.is_empty(),
            "{:?}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let surface = mesh_fire_cli::load_surface(&mesh, |_| {}).unwrap();
    let options = mesh_fire_cli::burn::BurnOptions {
        ignite: vec!["vertex:0".parse().unwrap()],
        ..Default::default()
    };
    let mut reports = Vec::new();
    let result = mesh_fire_cli::burn::burn_reporting(std::sync::Arc::new(surface), &options, |p| {
        reports.push(*p)
    })
    .unwrap();
    assert_eq!(reports.len() as u64, result.stats.steps);
    assert!(reports.windows(2).all(|w| w[1].time > w[0].time));
    let last = reports.last().unwrap();
    assert_eq!(last.time, result.stats.sim_seconds);
    assert!(last.burnt_fraction > 0.99, "{last:?}");
}
