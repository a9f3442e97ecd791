#!/usr/bin/python3
"""Convert a Keras Sequential model folder to an mbk model folder.

usage: tools/keras_to_mbk.py KERAS_DIR OUT_DIR [--input-markers A,B,...] [--output-markers X,Y,...]
                             [--reference NAME=A+B] [--extra-features height,mass] [--no-augmenter]

KERAS_DIR holds model.json (Keras's model.to_json()) and weights.h5 (model.save_weights(), or a
full model.save() file with a model_weights group), and optionally the augmenter files mean.npy,
std.npy and metadata.json (OpenCap's layout), which are copied along.

OUT_DIR receives (docs/model_format.md describes the format):
  model.json        the network: input size, and per layer its type, sizes, activations and the
                    .npy file of each weight
  <layer>.<weight>.npy   the weights, in Keras's layout and dtype
  augmenter.json    what a marker augmenter needs besides the network: input keypoints, output
                    markers, reference marker, extra features, normalisation files. Written when
                    the marker names are given, or recognised (OpenCap v0.3 lower / upper body:
                    a midHip reference and 47 -> 105 or 23 -> 24 features)
  mean.npy, std.npy, metadata.json   copied unchanged when present

Needs Debian's python3-h5py and python3-numpy (scripts/install-deps.sh installs them).
Exit status: 0 done, 1 bad input (the message names the file and what was expected), 2 usage.
"""

import argparse
import json
import os
import shutil
import sys

import h5py
import numpy as np

FORMAT = "mbk-sequential"
FORMAT_VERSION = 1
ACTIVATIONS = {"linear", "relu", "tanh", "sigmoid", "hard_sigmoid"}

# OpenCap marker augmenter v0.3 (Apache-2.0): the keypoints each model reads, in feature order,
# and the markers it predicts, in output order (as in OpenCap's utilsAugmenter and the marker
# names of the augmented .trc files it writes).
OPENCAP_V03 = {
    "lower": {
        "inputs": ["Neck", "RShoulder", "LShoulder", "RHip", "LHip", "RKnee", "LKnee", "RAnkle", "LAnkle",
                   "RHeel", "LHeel", "RSmallToe", "LSmallToe", "RBigToe", "LBigToe"],
        "outputs": ["r.ASIS_study", "L.ASIS_study", "r.PSIS_study", "L.PSIS_study", "r_knee_study",
                    "r_mknee_study", "r_ankle_study", "r_mankle_study", "r_toe_study", "r_5meta_study",
                    "r_calc_study", "L_knee_study", "L_mknee_study", "L_ankle_study", "L_mankle_study",
                    "L_toe_study", "L_calc_study", "L_5meta_study", "r_shoulder_study", "L_shoulder_study",
                    "C7_study", "r_thigh1_study", "r_thigh2_study", "r_thigh3_study", "L_thigh1_study",
                    "L_thigh2_study", "L_thigh3_study", "r_sh1_study", "r_sh2_study", "r_sh3_study",
                    "L_sh1_study", "L_sh2_study", "L_sh3_study", "RHJC_study", "LHJC_study"],
    },
    "upper": {
        "inputs": ["Neck", "RShoulder", "LShoulder", "RElbow", "LElbow", "RWrist", "LWrist"],
        "outputs": ["r_lelbow_study", "r_melbow_study", "r_lwrist_study", "r_mwrist_study", "L_lelbow_study",
                    "L_melbow_study", "L_lwrist_study", "L_mwrist_study"],
    },
}
# OpenCap's "midHip" reference is the mean of the two hip keypoints.
NAMED_REFERENCES = {"midHip": ["RHip", "LHip"]}


class ConversionError(Exception):
    """Bad input: printed as 'keras_to_mbk: <message>' with exit status 1."""


def fail(path, message):
    raise ConversionError(f"{path}: {message}")


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        fail(path, f"cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(path, f"line {e.lineno}: not valid JSON: {e.msg}")


def activation(path, where, config, key, default):
    name = config.get(key, default)
    if name is None:
        name = "linear"
    if isinstance(name, dict):  # serialised activation objects: {"class_name": ..., "config": ...}
        name = name.get("config", {}).get("name", name.get("class_name"))
    if name not in ACTIVATIONS:
        fail(path, f"{where}.{key}: activation '{name}' is not supported (expected one of {', '.join(sorted(ACTIVATIONS))})")
    return name


def reject_flags(path, where, config, keys):
    """Recurrent-layer options that change the function computed and that mbk does not implement."""
    for key in keys:
        if config.get(key, False) is True:
            fail(path, f"{where}.{key} = true is not supported")


def keras_layers(path, model):
    """The layer configs of a Keras Sequential model.json, as (class_name, config) pairs."""
    if model.get("class_name") != "Sequential":
        fail(path, f"class_name = {json.dumps(model.get('class_name'))}: expected a Sequential model")
    config = model.get("config")
    layers = config.get("layers") if isinstance(config, dict) else config  # Keras 2 / Keras 1 layouts
    if not isinstance(layers, list):
        fail(path, "config.layers: expected a list of layers")
    return [(l.get("class_name"), l.get("config", {})) for l in layers]


def input_size_of(path, layers):
    for class_name, config in layers:
        shape = config.get("batch_input_shape") or config.get("batch_shape")
        if shape:
            if not isinstance(shape[-1], int):
                fail(path, f"{config.get('name')}.batch_input_shape = {shape}: expected a fixed feature count")
            return shape[-1]
    fail(path, "no layer has a batch_input_shape: the input size is unknown")


def weight_arrays(h5_path, h5, layer_name):
    """The weight arrays of one layer, in Keras's saving order (weight_names)."""
    root = h5["model_weights"] if "model_weights" in h5 else h5
    if layer_name not in root:
        fail(h5_path, f"no weights for layer '{layer_name}'")
    group = root[layer_name]
    names = [n.decode() if isinstance(n, bytes) else str(n) for n in group.attrs.get("weight_names", [])]
    arrays = {}
    for n in names:
        short = n.split("/")[-1].split(":")[0]  # ".../lstm_cell_8/kernel:0" -> "kernel"
        arrays[short] = np.array(group[n])
    return arrays


def expect_weights(h5_path, layer_name, arrays, wanted):
    missing = [w for w in wanted if w not in arrays]
    if missing:
        fail(h5_path, f"layer '{layer_name}': missing weight(s) {', '.join(missing)} (found {', '.join(arrays) or 'none'})")


def convert_layers(model_path, h5_path, h5, layers, out_dir):
    """mbk layer descriptions; writes the weight .npy files into out_dir."""
    result = []

    def save(layer_name, weight, array):
        file_name = f"{layer_name}.{weight}.npy"
        np.save(os.path.join(out_dir, file_name), np.ascontiguousarray(array))
        return file_name

    for index, (class_name, config) in enumerate(layers):
        name = config.get("name", f"layer{index}")
        where = f"config.layers[{index}] ({class_name} '{name}')"
        if class_name in ("InputLayer", "Dropout", "SpatialDropout1D", "GaussianNoise", "GaussianDropout"):
            continue  # no effect at inference
        time_distributed = False
        if class_name == "TimeDistributed":
            inner = config.get("layer", {})
            if inner.get("class_name") != "Dense":
                fail(model_path, f"{where}: TimeDistributed({inner.get('class_name')}) is not supported, only TimeDistributed(Dense)")
            class_name, inner_config = "Dense", inner.get("config", {})
            time_distributed = True
            config = dict(inner_config, name=name)  # the weights are stored under the wrapper's name
        if class_name == "Dense":
            arrays = weight_arrays(h5_path, h5, name)
            expect_weights(h5_path, name, arrays, ["kernel"] + (["bias"] if config.get("use_bias", True) else []))
            kernel = arrays["kernel"]
            bias = arrays.get("bias", np.zeros(kernel.shape[1], kernel.dtype))
            result.append({"type": "dense", "name": name, "units": int(kernel.shape[1]),
                           "activation": activation(model_path, where, config, "activation", "linear"),
                           "time_distributed": time_distributed,
                           "weights": {"kernel": save(name, "kernel", kernel), "bias": save(name, "bias", bias)}})
        elif class_name in ("LSTM", "GRU"):
            reject_flags(model_path, where, config, ["go_backwards", "time_major", "return_state"])
            arrays = weight_arrays(h5_path, h5, name)
            expect_weights(h5_path, name, arrays,
                           ["kernel", "recurrent_kernel"] + (["bias"] if config.get("use_bias", True) else []))
            kernel, recurrent = arrays["kernel"], arrays["recurrent_kernel"]
            units = int(recurrent.shape[0])
            entry = {"type": class_name.lower(), "name": name, "units": units,
                     "activation": activation(model_path, where, config, "activation", "tanh"),
                     "recurrent_activation": activation(model_path, where, config, "recurrent_activation", "sigmoid"),
                     "return_sequences": bool(config.get("return_sequences", False)),
                     "weights": {"kernel": save(name, "kernel", kernel),
                                 "recurrent_kernel": save(name, "recurrent_kernel", recurrent)}}
            gates = 4 if class_name == "LSTM" else 3
            bias = arrays.get("bias", np.zeros((2, gates * units) if class_name == "GRU" else gates * units, kernel.dtype))
            if class_name == "GRU":
                if not config.get("reset_after", True):
                    fail(model_path, f"{where}.reset_after = false is not supported (only Keras 2's default, true)")
                if bias.shape != (2, gates * units):
                    fail(h5_path, f"layer '{name}': bias shape {bias.shape}, expected (2, {gates * units}) for reset_after")
                entry["weights"]["bias"] = save(name, "bias", bias[0])
                entry["weights"]["recurrent_bias"] = save(name, "recurrent_bias", bias[1])
            else:
                entry["weights"]["bias"] = save(name, "bias", bias)
            result.append(entry)
        else:
            fail(model_path, f"{where}: layer type {class_name} is not supported (expected LSTM, GRU, Dense, TimeDistributed(Dense))")
    if not result:
        fail(model_path, "no layer with weights")
    return result


def parse_reference(text):
    if "=" in text:
        name, parts = text.split("=", 1)
        return {"name": name, "mean_of": [p for p in parts.split("+") if p]}
    return {"name": text, "mean_of": NAMED_REFERENCES.get(text, [text])}


def augmenter_description(args, keras_dir, input_size, output_size):
    """augmenter.json content, or None when this is not (recognisably) a marker augmenter."""
    metadata_path = os.path.join(keras_dir, "metadata.json")
    metadata = read_json(metadata_path) if os.path.exists(metadata_path) else {}
    inputs = args.input_markers.split(",") if args.input_markers else None
    outputs = args.output_markers.split(",") if args.output_markers else None
    extra = [f for f in args.extra_features.split(",") if f]
    reference = args.reference or metadata.get("reference_marker")
    if inputs is None and outputs is None and reference == "midHip":
        for body, names in OPENCAP_V03.items():
            if (len(names["inputs"]) * 3 + len(extra) == input_size and len(names["outputs"]) * 3 == output_size):
                inputs, outputs = names["inputs"], names["outputs"]
                print(f"keras_to_mbk: recognised the OpenCap v0.3 {body}-body augmenter", file=sys.stderr)
    if inputs is None or outputs is None:
        if args.input_markers or args.output_markers:
            raise ConversionError("give both --input-markers and --output-markers")
        return None
    if reference is None:
        raise ConversionError("--reference is needed (no metadata.json with a reference_marker)")
    if len(inputs) * 3 + len(extra) != input_size:
        raise ConversionError(f"{len(inputs)} input markers x 3 + {len(extra)} extra features != the network's input size {input_size}")
    if len(outputs) * 3 != output_size:
        raise ConversionError(f"{len(outputs)} output markers x 3 != the network's output size {output_size}")
    description = {"input_markers": inputs, "reference_marker": parse_reference(reference),
                   "extra_features": extra, "position_scale": "height", "output_markers": outputs}
    for key, file_name in (("input_mean", "mean.npy"), ("input_std", "std.npy")):
        if os.path.exists(os.path.join(keras_dir, file_name)):
            description[key] = file_name
    return description


def convert(args):
    keras_dir, out_dir = args.keras_dir, args.out_dir
    model_path = os.path.join(keras_dir, "model.json")
    h5_path = os.path.join(keras_dir, "weights.h5")
    model = read_json(model_path)
    layers = keras_layers(model_path, model)
    input_size = input_size_of(model_path, layers)
    if not os.path.exists(h5_path):
        fail(h5_path, "missing (expected the Keras weights)")
    os.makedirs(out_dir, exist_ok=True)
    try:
        h5 = h5py.File(h5_path, "r")
    except OSError as e:
        fail(h5_path, f"not a readable HDF5 file: {e}")
    with h5:
        mbk_layers = convert_layers(model_path, h5_path, h5, layers, out_dir)
    description = {"format": FORMAT, "format_version": FORMAT_VERSION,
                   "source": f"Keras {model.get('keras_version', '?')} ({model.get('backend', '?')}) model "
                             f"'{model.get('config', {}).get('name', '?')}', converted by tools/keras_to_mbk.py",
                   "input_size": input_size, "layers": mbk_layers}
    with open(os.path.join(out_dir, "model.json"), "w", encoding="utf-8") as f:
        json.dump(description, f, indent=2)
        f.write("\n")
    for file_name in ("mean.npy", "std.npy", "metadata.json"):
        src = os.path.join(keras_dir, file_name)
        if os.path.exists(src):
            shutil.copyfile(src, os.path.join(out_dir, file_name))
    augmenter = None if args.no_augmenter else augmenter_description(args, keras_dir, input_size, mbk_layers[-1]["units"])
    if augmenter:
        with open(os.path.join(out_dir, "augmenter.json"), "w", encoding="utf-8") as f:
            json.dump(augmenter, f, indent=2)
            f.write("\n")
    print(f"keras_to_mbk: wrote {out_dir} ({len(mbk_layers)} layers, {input_size} -> {mbk_layers[-1]['units']}"
          f"{', augmenter' if augmenter else ''})", file=sys.stderr)


def main(argv):
    parser = argparse.ArgumentParser(prog="keras_to_mbk.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("keras_dir", metavar="KERAS_DIR")
    parser.add_argument("out_dir", metavar="OUT_DIR")
    parser.add_argument("--input-markers", help="comma-separated keypoint names, in feature order")
    parser.add_argument("--output-markers", help="comma-separated marker names, in output order")
    parser.add_argument("--reference", help="reference marker: NAME (a keypoint, or midHip) or NAME=A+B (mean of A and B)")
    parser.add_argument("--extra-features", default="height,mass",
                        help="features appended after the positions, in order (default height,mass)")
    parser.add_argument("--no-augmenter", action="store_true", help="write the network only, no augmenter.json")
    args = parser.parse_args(argv)
    try:
        convert(args)
    except ConversionError as e:
        print(f"keras_to_mbk: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
