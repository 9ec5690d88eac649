//! CLI of the exports to other codes (issue 9): `export-lammps`.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Subcommand, ValueEnum};

use hcpdem::cases::scene_case_id;
use hcpdem::export::lammps::{self, BondStyle};
use hcpdem::lab::IdtTest;
use hcpdem::scene::{AnyScene, Scene};
use hcpdem::specimen::{self, SpecimenParams};

/// Bond style of the export.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum BondsArg {
    /// harmonic when every law has ks = 0 and bonds do not break, else bpm/rotational.
    Auto,
    /// bond_style bpm/rotational (normal + shear springs, rotation).
    Bpm,
    /// bond_style harmonic (normal springs only).
    Harmonic,
}

/// Export subcommands.
#[derive(Subcommand)]
pub enum ExportCommand {
    /// Write a LAMMPS data file, input script and case-info.json for a scene (or a specimen).
    ExportLammps {
        /// Scene file (TOML); omit with --specimen, --idt or --bench-balls.
        #[arg(required_unless_present_any = ["specimen", "bench_balls", "idt"])]
        scene: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Bond style.
        #[arg(long, value_enum, default_value = "auto")]
        bonds: BondsArg,
        /// Case id in the results (default: scene.<file stem>, the id of `cases export`).
        #[arg(long)]
        case_id: Option<String>,
        /// Export a Table 1 specimen model instead of a scene (no walls: for the IDT test with its
        /// strips, --idt).
        #[arg(long, conflicts_with = "scene")]
        specimen: bool,
        /// Specimen: Table 1 mix (default 1).
        #[arg(long, requires = "specimen")]
        mix: Option<u32>,
        /// Specimen: seed (default 7).
        #[arg(long, requires = "specimen")]
        seed: Option<u64>,
        /// A timing deck of the `bench-dem` lattice of about this many balls instead (same model,
        /// step, damping and initial velocities; --bonds harmonic: normal springs on point masses).
        #[arg(long, conflicts_with_all = ["scene", "specimen"])]
        bench_balls: Option<u32>,
        /// Timing deck: steps (default 200).
        #[arg(long, requires = "bench_balls")]
        bench_steps: Option<u64>,
        /// An IDT scene file (an `[idt]` table, e.g. spec/scenes/idt/*.toml): the specimen, the two
        /// seated loading strips (moving `fix wall/gran/region` walls), hcpdem's rate, time step,
        /// damping and stop rule, and the curve (`curve.lammps.txt`) every sample.
        #[arg(long, conflicts_with_all = ["scene", "specimen", "bench_balls"])]
        idt: Option<PathBuf>,
        /// IDT: bonds never break (`break no`): the elastic mapping alone; the bond forces and
        /// positions are dumped at each stop check (bonds.dump, atoms.dump) for the break rules.
        #[arg(long, requires = "idt")]
        unbreakable: bool,
        /// IDT: override the scene's displacement limit, m.
        #[arg(long, allow_negative_numbers = true, requires = "idt")]
        max_displacement_m: Option<f64>,
    },
}

/// Dispatch an export subcommand.
pub fn run(cmd: ExportCommand) -> Result<()> {
    let ExportCommand::ExportLammps {
        scene,
        out,
        bonds,
        case_id,
        specimen: is_specimen,
        mix,
        seed,
        bench_balls,
        bench_steps,
        idt,
        unbreakable,
        max_displacement_m,
    } = cmd;
    // options of one kind of deck given with another (clap drops a requirement that conflicts with
    // a present option, so these are checked here)
    let misplaced = [
        (unbreakable && idt.is_none(), "--unbreakable", "--idt SCENE.toml"),
        (max_displacement_m.is_some() && idt.is_none(), "--max-displacement-m", "--idt SCENE.toml"),
        ((mix.is_some() || seed.is_some()) && !is_specimen, "--mix and --seed", "--specimen"),
        (bench_steps.is_some() && bench_balls.is_none(), "--bench-steps", "--bench-balls N"),
    ];
    if let Some((_, opt, with)) = misplaced.iter().find(|m| m.0) {
        return Err(crate::Usage(format!("{opt} can be given only with {with}")).into());
    }
    let (mix, seed, bench_steps) = (mix.unwrap_or(1), seed.unwrap_or(7), bench_steps.unwrap_or(200));
    let style = match bonds {
        BondsArg::Auto => BondStyle::Auto,
        BondsArg::Bpm => BondStyle::BpmRotational,
        BondsArg::Harmonic => BondStyle::Harmonic,
    };
    // the scene (and a mix file an IDT scene names) against the deck's directory, before anything
    let mut guard = hcpdem::fsio::Guard::new();
    let idt_scene = match &idt {
        Some(path) => {
            guard.input("--idt", path);
            match AnyScene::from_file(path)? {
                AnyScene::Idt(s) => {
                    if let Some(m) = &s.specimen.mix_file {
                        guard.input(&format!("specimen.mix_file of {}", path.display()), m);
                    }
                    Some(s)
                }
                AnyScene::Box(_) => bail!("--idt {}: not an IDT scene (it has no [idt] table)", path.display()),
            }
        }
        None => None,
    };
    if let Some(s) = &scene {
        guard.input("SCENE", s);
    }
    guard.output_set_of("--out", &out, &lammps::DECK_FILES);
    guard.check()?;
    if let Some(balls) = bench_balls {
        let deck = lammps::bench_deck(balls, bench_steps, style)?;
        return report(&deck, &lammps::write(&deck, &out)?);
    }
    if let (Some(path), Some(mut scene)) = (idt, idt_scene) {
        if style == BondStyle::Harmonic {
            bail!("--bonds harmonic: an IDT specimen's bonds break and carry shear; use bpm/rotational");
        }
        if let Some(x) = max_displacement_m {
            scene.idt.max_displacement_m = Some(x);
            scene.idt.max_steps = None;
        }
        let test = IdtTest::from_scene(&scene)?;
        let setup = test.setup(|_| {})?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        let id = case_id.unwrap_or_else(|| format!("idt.{stem}"));
        let title = if unbreakable { format!("{}, bonds unbreakable", test.name) } else { test.name.clone() };
        let (model, run) = lammps::idt_run(&setup, &id, &title, !unbreakable)?;
        let deck = lammps::deck(&model, &run)?;
        return report(&deck, &lammps::write(&deck, &out)?);
    }
    let (model, run) = match (scene, is_specimen) {
        (Some(path), false) => {
            let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            let id = case_id.unwrap_or_else(|| scene_case_id(&stem));
            lammps::scene_run(&Scene::from_file(&path)?, &id, style)?
        }
        (None, true) => {
            let built = specimen::build(&SpecimenParams::table1(mix, seed)?, |_| {})?;
            let id = case_id.unwrap_or_else(|| format!("specimen.mix{mix}.seed{seed}"));
            if style == BondStyle::Harmonic {
                bail!("--bonds harmonic: a specimen's bonds break, and harmonic bonds cannot");
            }
            let run = lammps::unloaded_run(&built.model, &id, &format!("Table 1 mix {mix}, seed {seed}, no walls"))?;
            (built.model, run)
        }
        _ => bail!("give a scene file or --specimen"),
    };
    let deck = lammps::deck(&model, &run)?;
    report(&deck, &lammps::write(&deck, &out)?)
}

fn report(deck: &lammps::LammpsDeck, files: &[PathBuf]) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "{}: {} balls, {} bonds ({}), {} bond types, pair {}",
        deck.info.case,
        deck.info.balls,
        deck.info.bonds,
        deck.info.bond_style,
        deck.info.bond_types.len(),
        if deck.info.pair_granular { "granular" } else { "none" }
    )?;
    for f in files {
        writeln!(stdout, "wrote {}", f.display())?;
    }
    Ok(())
}
