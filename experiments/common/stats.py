"""What the experiments' summaries share (experiments/common/README.md)."""
import random
import statistics


def mean_sd(values, pm="±"):
    """The mean and the sample sd of the values that were measured; "n/a" when none was."""
    values = [v for v in values if v is not None]
    if not values:
        return "n/a"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} {pm} {statistics.stdev(values):.3f}"


def bootstrap_interval(units, statistic, resamples=2000, seed=43, level=0.95):
    """The percentile bootstrap interval of statistic(sample) over the units resampled with
    replacement (nearest order statistics): (low, high), or (None, None) below two units."""
    units = list(units)
    if len(units) < 2:
        return None, None
    rng = random.Random(seed)
    boots = sorted(statistic([rng.choice(units) for _ in units]) for _ in range(resamples))
    tail = (1 - level) / 2
    return boots[max(int(tail * resamples) - 1, 0)], boots[int((1 - tail) * resamples) - 1]


def frame_mae(episodes, resamples=2000, seed=43):
    """MAE over every scored frame of eval.json episodes, and its 95% bootstrap interval over episodes
    (the episodes resampled with replacement): (mae, low, high), or (None, None, None) over no frame."""
    scored = [(e["mae"], sum(p is not None for p in e["predicted"])) for e in episodes]
    eps = [(mae * n, n) for mae, n in scored if mae is not None and n > 0]  # (summed error, frames scored)
    if not eps:
        return None, None, None

    def mae(sample):
        return sum(err for err, _ in sample) / sum(n for _, n in sample)

    return (mae(eps),) + bootstrap_interval(eps, mae, resamples, seed)
