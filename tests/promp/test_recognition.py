"""S17 distances at each task's best speed (the refits' task comparison)."""

import numpy as np

from teleoplog.promp.recognition import MAX_DISTANCE_POINTS, ModulatedDistances, TaskBank


def _direct(bank: TaskBank, t_s: np.ndarray, y: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """Per task, the smallest S17 distance over the alphas (each alpha on every task)."""
    n_tasks = len(bank.names)
    if len(t_s) > MAX_DISTANCE_POINTS:
        keep = np.linspace(0, len(t_s) - 1, MAX_DISTANCE_POINTS).round().astype(np.intp)
        t_s, y = t_s[keep], y[keep]
    return np.min([bank.distances(t_s, y, np.full(n_tasks, alpha)) for alpha in alphas],
                  axis=0)


def test_growing_motion_gives_the_distances_of_its_observations_so_far(trained_model,
                                                                       test_motions):
    bank = TaskBank(trained_model)
    alphas = np.geomspace(0.7, 1.4, 6)
    motion = test_motions[0].demo
    t_s = (motion.stamps_ns - motion.stamps_ns[0]) / 1e9
    running = ModulatedDistances(bank, alphas)
    for n in (1, 37, 80, 130, 250, len(t_s)):
        # Kept from the earlier calls or computed now: the same as from scratch.
        distances = running(t_s[:n], motion.values[:n])
        np.testing.assert_allclose(distances, _direct(bank, t_s[:n], motion.values[:n], alphas),
                                   rtol=1e-12)
        np.testing.assert_allclose(
            distances, ModulatedDistances(bank, alphas)(t_s[:n], motion.values[:n]), rtol=1e-12)
    assert len(t_s) > 2 * MAX_DISTANCE_POINTS


def test_the_motions_task_is_the_closest_at_its_best_speed(trained_model, test_motions):
    bank = TaskBank(trained_model)
    alphas = np.geomspace(0.6, 1.6, 15)
    for motion in test_motions:
        demo = motion.demo
        start = np.searchsorted(demo.stamps_ns, motion.motion_start_ns)
        t_s = (demo.stamps_ns[start:] - demo.stamps_ns[start]) / 1e9
        distances = ModulatedDistances(bank, alphas)(t_s, demo.values[start:])
        assert bank.names[int(np.argmin(distances))] == demo.task
