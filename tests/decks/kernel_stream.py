"""The kernels' random stream of decks/in.tadd, written anew in exact integers: MINSTD
(Park and Miller, x -> 16807 x mod 2^31 - 1) from x_0 = the run's seed_cup1; number j of kernel
id is element 4 id + j; Box-Muller normals from numbers (0, 1) and (2, 3); lognormal values of
the cup's mean and coefficient of variation, the hull cut at 1."""
import math

M = 2 ** 31 - 1


def uniform(seed, kernel, j):
    return seed * pow(16807, 4 * kernel + j, M) % M / M


def normal(seed, kernel, first):
    return (math.sqrt(-2.0 * math.log(uniform(seed, kernel, first)))
            * math.cos(2.0 * math.pi * uniform(seed, kernel, first + 1)))


def lognormal(mean, cv, z):
    s = math.sqrt(math.log(1.0 + cv * cv))
    return mean * math.exp(s * z - s * s / 2.0)


def kernel_G(seed, kernel, mean, cv):
    return lognormal(mean, cv, normal(seed, kernel, 0))


def kernel_hull(seed, kernel, mean, cv):
    return min(lognormal(mean, cv, normal(seed, kernel, 2)), 1.0)
