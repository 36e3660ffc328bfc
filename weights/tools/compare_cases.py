"""The case options the compare_*_upstream.py tools share: sizes, iterations, the extra long run,
seed, float64 check and threads."""
import torch


def add_arguments(parser, sizes="128x160,96x352", long_size="64x96"):
    parser.add_argument("--sizes", default=sizes, help="HxW list, each a multiple of 32")
    parser.add_argument("--iters", type=int, default=4)
    parser.add_argument("--long-size", default=long_size, help="size of the extra long run ('' skips it)")
    parser.add_argument("--long-iters", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fp64", action="store_true", help="also compare both with our float64 run")
    parser.add_argument("--threads", type=int, default=0, help="torch threads (0: torch default)")


def cases(args):
    """(size text, h, w, iterations) per case; sets the thread count first."""
    if args.threads:
        torch.set_num_threads(args.threads)
    sizes = [(s, args.iters) for s in args.sizes.split(",") if s]
    if args.long_size:
        sizes.append((args.long_size, args.long_iters))
    return [(s, *map(int, s.split("x")), iters) for s, iters in sizes]
