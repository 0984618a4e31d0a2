#!/usr/bin/env python3
"""The ensemble update of bamddpg_bench written in PyTorch, as the reference the bench is held to.

The same work per member update as `bamddpg_bench` (src/tools/bench_main.cpp): a minibatch of 64
drawn from a 100000-transition replay of random data, the target actor and target critic forward,
the critic's TD step (forward, backward, Adam), the actor's step through the updated critic
(forward both, backward, Adam), and both soft target updates; actor 29-300-600-3 (tanh), critic
32-300-600-1, float32, N = 5 members. Two forms are timed, each with 1 and 2 threads, and the best
is what counts:

- loop: each member its own modules and torch.optim.Adam, updated one after the other;
- batched: the members' weights stacked, every layer one torch.baddbmm over the members, one Adam
  over the stacked parameters (foreach), so the N updates are single kernels.

Prints `key: value` lines: pytorch_<form>_<threads>t_member_updates_per_s and
pytorch_best_member_updates_per_s. Needs Debian's python3-torch and libopenblas0-pthread (Debian's
torch takes whichever libblas.so.3 is the system's; the reference BLAS is far slower);
scripts/bench_update.sh installs them and runs this beside bamddpg_bench.
"""
import argparse
import os
import time

# One BLAS thread: torch's own threads (set_num_threads) parallelise the work, and OpenBLAS's
# pool beside them oversubscribes the cores (measured here: 38-77 updates/s on 2 threads with
# both pools, 198-243 with this). Set OPENBLAS_NUM_THREADS to try others.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import torch  # noqa: E402 (after the environment it reads)

STATE, ACTION, HIDDEN, BATCH, CAPACITY = 29, 3, (300, 600), 64, 100000


def mlp(sizes, out_activation):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        layers.append(torch.nn.ReLU() if i + 2 < len(sizes) else out_activation)
    return torch.nn.Sequential(*layers)


def soft_update(target, source, tau):
    """target += tau (source - target), as two foreach kernels (1.13 has no _foreach_lerp_)."""
    with torch.no_grad():
        torch._foreach_mul_(target, 1 - tau)
        torch._foreach_add_(target, source, alpha=tau)


class Replay:
    def __init__(self, generator):
        self.s = torch.rand(CAPACITY, STATE, generator=generator) * 2 - 1
        self.a = torch.rand(CAPACITY, ACTION, generator=generator) * 2 - 1
        self.r = torch.rand(CAPACITY, 1, generator=generator) * 2 - 1
        self.s2 = torch.rand(CAPACITY, STATE, generator=generator) * 2 - 1
        self.done = (torch.arange(CAPACITY) % 100 == 0).float().unsqueeze(1)

    def sample(self, generator, members=None):
        shape = (BATCH,) if members is None else (members, BATCH)
        idx = torch.randint(0, CAPACITY // 2, shape, generator=generator)  # a member's half
        return self.s[idx], self.a[idx], self.r[idx], self.s2[idx], self.done[idx]


class LoopMember:
    def __init__(self):
        self.actor = mlp([STATE, *HIDDEN, ACTION], torch.nn.Tanh())
        self.critic = mlp([STATE + ACTION, *HIDDEN, 1], torch.nn.Identity())
        self.actor_target = mlp([STATE, *HIDDEN, ACTION], torch.nn.Tanh())
        self.critic_target = mlp([STATE + ACTION, *HIDDEN, 1], torch.nn.Identity())
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=1e-4, foreach=True)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=1e-3, foreach=True)

    def update(self, batch, gamma=0.99, tau=0.001):
        s, a, r, s2, done = batch
        with torch.no_grad():
            target = r + gamma * (1 - done) * self.critic_target(torch.cat([s2, self.actor_target(s2)], 1))
        critic_loss = torch.nn.functional.mse_loss(self.critic(torch.cat([s, a], 1)), target)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        actor_loss = -self.critic(torch.cat([s, self.actor(s)], 1)).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        soft_update(list(self.critic_target.parameters()), list(self.critic.parameters()), tau)
        soft_update(list(self.actor_target.parameters()), list(self.actor.parameters()), tau)


class StackedMlp:
    """N networks of one shape, each layer's weights stacked: x is members x batch x in."""

    def __init__(self, members, sizes, out_activation):
        self.out_activation = out_activation
        self.weights, self.biases = [], []
        for i in range(len(sizes) - 1):
            bound = 1 / sizes[i] ** 0.5
            w = (torch.rand(members, sizes[i], sizes[i + 1]) * 2 - 1) * bound
            b = (torch.rand(members, 1, sizes[i + 1]) * 2 - 1) * bound
            self.weights.append(w.requires_grad_())
            self.biases.append(b.requires_grad_())

    def parameters(self):
        return self.weights + self.biases

    def copy(self):
        other = StackedMlp.__new__(StackedMlp)
        other.out_activation = self.out_activation
        other.weights = [w.detach().clone() for w in self.weights]
        other.biases = [b.detach().clone() for b in self.biases]
        return other

    def __call__(self, x):
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            x = torch.relu(x) if i < last else self.out_activation(x)
        return x


class BatchedMembers:
    def __init__(self, members):
        self.actor = StackedMlp(members, [STATE, *HIDDEN, ACTION], torch.tanh)
        self.critic = StackedMlp(members, [STATE + ACTION, *HIDDEN, 1], lambda x: x)
        self.actor_target = self.actor.copy()
        self.critic_target = self.critic.copy()
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=1e-4, foreach=True)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=1e-3, foreach=True)

    def update(self, batch, gamma=0.99, tau=0.001):
        s, a, r, s2, done = batch
        with torch.no_grad():
            target = r + gamma * (1 - done) * self.critic_target(torch.cat([s2, self.actor_target(s2)], 2))
        # Summed over members (each member's mean loss): every member gets its own gradient.
        critic_loss = ((self.critic(torch.cat([s, a], 2)) - target) ** 2).mean(dim=(1, 2)).sum()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        actor_loss = -self.critic(torch.cat([s, self.actor(s)], 2)).mean(dim=(1, 2)).sum()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        soft_update(self.critic_target.parameters(), self.critic.parameters(), tau)
        soft_update(self.actor_target.parameters(), self.actor.parameters(), tau)


def time_form(form, members, seconds, replay, generator):
    if form == "loop":
        agents = [LoopMember() for _ in range(members)]

        def step():
            for agent in agents:
                agent.update(replay.sample(generator))
    else:
        agent = BatchedMembers(members)

        def step():
            agent.update(replay.sample(generator, members))

    for _ in range(3):
        step()
    rounds, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step()
        rounds += 1
    return rounds * members / (time.perf_counter() - start)


def blas_library():
    """The BLAS this process loaded (Debian's torch takes whichever libblas.so.3 the system's
    alternative names: the reference BLAS unless OpenBLAS is installed)."""
    with open("/proc/self/maps") as maps:
        names = {line.split()[-1].rsplit("/", 1)[-1] for line in maps if "blas" in line}
    return ", ".join(sorted(names)) or "none"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--members", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=3.0, help="per form and thread count")
    parser.add_argument("--threads", default="1,2", help="thread counts to try, comma-separated")
    args = parser.parse_args()
    torch.manual_seed(1)
    generator = torch.Generator().manual_seed(2)
    replay = Replay(generator)
    print(f"pytorch_version: {torch.__version__}")
    print(f"pytorch_blas: {blas_library()}")
    best = 0.0
    for threads in [int(t) for t in args.threads.split(",")]:
        torch.set_num_threads(threads)
        for form in ("loop", "batched"):
            rate = time_form(form, args.members, args.seconds, replay, generator)
            print(f"pytorch_{form}_{threads}t_member_updates_per_s: {rate:.1f}", flush=True)
            best = max(best, rate)
    print(f"pytorch_best_member_updates_per_s: {best:.1f}")


if __name__ == "__main__":
    main()
