"""The one root finder of the model: bisection, every element at once."""
import numpy as np

HALVINGS = 60  # a bracket of width w halved 60 times is w / 2^60: below a double's last bit for w <= 1


def bisect(root_above, low, high, halvings=HALVINGS):
    """Bracket, elementwise, where a monotonic function crosses its target.

    Parameters
    ----------
    root_above : callable
        x -> bool array: True where the root lies above x (the function is still short of its target at x).
    low, high : float or array_like
        The bracket, low <= root <= high, broadcast together.
    halvings : int, optional
        How many times the bracket is halved.

    Returns
    -------
    (ndarray, ndarray)
        The final bracket (low, high).
    """
    low, high = (np.array(x, dtype=float) for x in np.broadcast_arrays(low, high))
    for _ in range(halvings):
        middle = (low + high) / 2
        above = root_above(middle)
        low, high = np.where(above, middle, low), np.where(above, high, middle)
    return low, high
