"""`mapnav train CONFIG.yaml [--resume] [--out DIR]`: train RoboMAP on `mapnav datagen` shards.

A config with `kind: text` (configs/train/text.yaml) trains the text side instead: text-only, from
the training grammar, `--out` naming its .safetensors file. `kind: ground_stream` trains the ground-plane
relation stream; `kind: confidence` (configs/train/confidence.yaml) fits the robomap grounder's confidence
calibration on val, `--out` naming its .json file.

The config is a typed YAML file (see configs/train/sim-small.yaml; unknown keys are an error).
`--resume` continues exactly from OUT/last.safetensors; `--out` overrides the config's output directory.
`--calibrate-only` (a `kind: text` config) redoes only the choice of how the image model hears the text
side, for a new image model.
"""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command("train")
    def train_cmd(
        config: Path = typer.Argument(..., help="training config YAML, e.g. configs/train/sim-small.yaml"),
        resume: bool = typer.Option(False, "--resume", help="continue from the last checkpoint in OUT"),
        out: Path = typer.Option(None, "--out", help="output directory (overrides the config's `out`)"),
        model: str = typer.Option(None, help="override the model preset, e.g. sim-small-attn, sim-small-tokens"),
        decoder: str = typer.Option(None, help="override the decoder (ablation): ahd, bilinear, deconv, pixelshuffle"),
        loss: str = typer.Option(None, help="override the loss: bce or softmax_ce"),
        fusion: str = typer.Option(None, help="override the text fusion: film, attention, film_attention"),
        steps: int = typer.Option(None, help="override the number of steps"),
        calibrate_only: bool = typer.Option(False, "--calibrate-only", help="for a `kind: text` config: keep the "
                                            "text side at `out` and choose only how the image model hears it "
                                            "(after the image model changed)"),
    ) -> None:
        """Train the RoboMAP grounding model (or, for a `kind: text` config, its text side; for a
        `kind: ground_stream` config, its ground-plane relation stream; for a `kind: confidence` config,
        calibrate its confidence on val)."""
        import json

        from mapnav.robomap.train import config_kind, load_train_config, train

        if config_kind(config) == "text":
            from mapnav.robomap.text_training import train_text_side
            from mapnav.robomap.understanding import load_text_train_config

            tcfg = load_text_train_config(config, out=out, steps=steps)
            if calibrate_only:
                from mapnav.robomap.text_training import recalibrate_conditioning

                report = recalibrate_conditioning(tcfg)
                typer.echo(json.dumps({"out": str(tcfg.out), "conditioning": report}))
                return
            _, metrics = train_text_side(tcfg)
            typer.echo(json.dumps({"out": str(tcfg.out), "seconds": metrics["seconds"],
                                   "val_relation": metrics["val"]["relation"],
                                   "val_referent": metrics["val"]["referent"], "history": metrics["history"]}))
            return

        if calibrate_only:
            from mapnav.errors import MapnavError

            raise MapnavError("--calibrate-only is for a `kind: text` config")

        if config_kind(config) == "ground_stream":
            from mapnav.robomap.ground_train import load_stream_config, train_stream

            scfg = load_stream_config(config, out=out, steps=steps)
            metrics = train_stream(scfg)
            typer.echo(json.dumps({"out": str(scfg.out), "best_step": metrics["best_step"], "val": metrics["val"],
                                   "timing": metrics["timing"]}))
            return

        if config_kind(config) == "confidence":
            from mapnav.robomap.confidence import calibrate, load_confidence_config
            from mapnav.robomap.grounder import RobomapGrounder

            ccfg = load_confidence_config(config, out=out)
            grounder = RobomapGrounder(threads=ccfg.threads, ground_stream=False, calibrated=False)
            doc = calibrate(ccfg, grounder)
            typer.echo(json.dumps({"out": str(ccfg.out), "calibration": doc["calibration"], "val": doc["val"],
                                   "val_instruction_peak_alone": doc["val_instruction_peak_alone"]}))
            return

        cfg = load_train_config(config, out=out, model=model, decoder=decoder, loss=loss, fusion=fusion, steps=steps)
        metrics = train(cfg, resume=resume)
        typer.echo(json.dumps({"out": str(cfg.out), **metrics}))
