"""Reading and writing safetensors files without the safetensors package (not in Debian).

Format: 8-byte little-endian header length, a JSON header mapping names to
{dtype, shape, data_offsets} (offsets relative to the data section) plus an optional
"__metadata__" of strings, then the raw little-endian tensor bytes.
"""
import json
import os
import struct

import numpy as np
import torch

_TO_NUMPY = {"F64": np.float64, "F32": np.float32, "F16": np.float16, "I64": np.int64, "I32": np.int32,
             "I16": np.int16, "I8": np.int8, "U8": np.uint8, "BOOL": np.bool_}
_FROM_TORCH = {torch.float64: "F64", torch.float32: "F32", torch.float16: "F16", torch.bfloat16: "BF16",
               torch.int64: "I64", torch.int32: "I32", torch.int16: "I16", torch.int8: "I8", torch.uint8: "U8",
               torch.bool: "BOOL"}


class SafetensorsError(ValueError):
    pass


def save(path, tensors, metadata=None):
    """tensors: dict name -> torch.Tensor (written in insertion order); metadata: dict str -> str."""
    header, blobs, offset = {}, [], 0
    if metadata:
        header["__metadata__"] = {str(k): str(v) for k, v in metadata.items()}
    for name, t in tensors.items():
        t = t.detach().contiguous().cpu()
        if t.dtype not in _FROM_TORCH:
            raise SafetensorsError(f"tensor '{name}': dtype {t.dtype} cannot be stored")
        raw = (t.view(torch.int16) if t.dtype == torch.bfloat16 else t).numpy().tobytes()
        header[name] = {"dtype": _FROM_TORCH[t.dtype], "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - len(text) % 8) % 8)  # 8-byte aligned data section
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for raw in blobs:
            f.write(raw)
    os.replace(tmp, path)


def load(path):
    """Returns (dict name -> torch.Tensor, metadata dict). Validates like the C++ loader."""
    with open(path, "rb") as f:
        blob = f.read()
    if len(blob) < 8:
        raise SafetensorsError(f"'{path}': {len(blob)} bytes, too short for a safetensors header")
    (n,) = struct.unpack("<Q", blob[:8])
    if 8 + n > len(blob):
        raise SafetensorsError(f"'{path}': header length {n} runs past the end of the file ({len(blob)} bytes)")
    try:
        header = json.loads(blob[8:8 + n])
    except ValueError as e:
        raise SafetensorsError(f"'{path}': the header is not valid JSON: {e}") from None
    if not isinstance(header, dict):
        raise SafetensorsError(f"'{path}': the header is not a JSON object")
    data = memoryview(blob)[8 + n:]
    metadata = header.pop("__metadata__", {})
    tensors, ranges = {}, []
    for name, info in header.items():
        dtype, shape, (begin, end) = info["dtype"], info["shape"], info["data_offsets"]
        if dtype != "BF16" and dtype not in _TO_NUMPY:
            raise SafetensorsError(f"'{path}': tensor '{name}': unknown dtype {dtype}")
        width = 2 if dtype == "BF16" else np.dtype(_TO_NUMPY[dtype]).itemsize
        if not 0 <= begin <= end <= len(data) or end - begin != int(np.prod(shape, dtype=np.int64)) * width:
            raise SafetensorsError(f"'{path}': tensor '{name}': data_offsets [{begin}, {end}] do not fit "
                                   f"shape {shape} of {dtype} in {len(data)} data bytes")
        ranges.append((begin, end, name))
        if dtype == "BF16":
            arr = np.frombuffer(data[begin:end], dtype=np.int16).reshape(shape)
            tensors[name] = torch.from_numpy(arr.copy()).view(torch.bfloat16)
        else:
            arr = np.frombuffer(data[begin:end], dtype=_TO_NUMPY[dtype]).reshape(shape)
            tensors[name] = torch.from_numpy(arr.copy())
    ranges.sort()
    for (b0, e0, n0), (b1, e1, n1) in zip(ranges, ranges[1:]):
        if b1 < e0 and e1 > b1:
            raise SafetensorsError(f"'{path}': tensors '{n0}' and '{n1}' overlap")
    return tensors, metadata
