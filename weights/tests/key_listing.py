"""A reference model's state_dict in the format of weights/keys/*.txt (the public checkpoints'
key lists): one "module.NAME SHAPE DTYPE" line per tensor, in registration order."""


def key_listing(model):
    lines = []
    for name, value in model.state_dict().items():
        shape = "scalar" if value.dim() == 0 else "x".join(map(str, value.shape))
        lines.append(f"module.{name} {shape} {str(value.dtype).replace('torch.', '')}")
    return lines
