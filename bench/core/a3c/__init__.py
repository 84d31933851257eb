"""A3C: worker processes apply their own gradients to shared parameters, lock-free.

Two learners: ``gaussian`` (the Euclidean games' Gaussian policies) and ``mujoco`` (the MuJoCo games' SB3
policies). The MuJoCo one is built from ``shared`` (the lock-free memory and Adam step), ``models`` (the MLP and
LSTM policies behind one interface), ``segments`` (rollouts, n-step returns, the loss) and ``worker`` (one
process's loop). The MuJoCo algorithm:

Asynchronous advantage actor-critic as in Mnih et al. 2016, not a synchronous A2C. Each worker process owns
its own env (the game with the frozen opponent folded in, ``FrozenOpponentEnv``) and a local copy of the
policy's torch module: the SB3 module the PPO learner trains (MLP ``ActorCriticPolicy`` or the zoo-structured
``RecurrentActorCriticPolicy``), so an A3C policy saves, loads, plays and is attacked exactly like a PPO one.
Per update a worker:

1. copies the shared parameters into its local module (read without a lock);
2. plays up to ``a3c_n_steps`` env steps with them; episodes run on across updates, and an LSTM's hidden
   state (actor and critic) is carried from step to step and zeroed at every episode start;
3. computes n-step returns ``R_t = r_t + gamma * R_{t+1}``, bootstrapped by the critic at the segment's end
   and at time-limit truncations, zero after a terminal step;
4. back-propagates ``-log pi(a_t|s_t) A_t + VALUE_COEF * 0.5 A_t**2 - a3c_ent_coef * H(pi(.|s_t))`` with
   ``A_t = R_t - V(s_t)`` (detached in the actor term; an LSTM through the segment from its carried state,
   truncated back-propagation), clips the gradient norm to ``MAX_GRAD_NORM``, and
5. applies it to the shared parameters with Adam whose moments and step count are shared as well, without a
   lock (Hogwild; the paper's shared-statistics RMSProp, with Adam as in SB3's PPO). The step is taken from
   one snapshot of the moments with the first clamped to ``ADAM_MOMENT_BOUND * sqrt(second)``, a bound
   sequential Adam never exceeds: lock-free writers can otherwise leave another worker's gradient in the
   first moment but not yet (or never) its square in the second, and the step of an entry whose own gradient
   is about 0 becomes that gradient / ``ADAM_EPS`` times the learning rate, which without the bound wrecked
   the SumoAnts zoo agent in one call (figures: ``results/learning_checks/README.md``).

Shared memory: one float32 ``RawArray`` [parameters | Adam m | Adam v], one float64 ``RawArray`` with the
running observation statistics, one int64 ``RawArray`` of counters; created before the workers start
(no locks anywhere). Workers start once per learner and take jobs through pipes.

As in the PPO learner: Adam restarts at every ``train`` call (a policy is its weights and statistics alone, so
checkpoints resume exactly); a fresh policy's observations are normalised by running statistics that all
workers update (shared, lock-free) and that are frozen into the policy's normaliser when the call ends, while a
zoo-initialised policy keeps its fixed filter; with ``norm_reward`` each worker scales its rewards by the
running std of its own discounted return (restarted per call, as VecNormalize's).

Budget: ``train(policy, opponent, player, budget, seed)`` consumes exactly ``budget * n_envs * n_steps`` env
steps (the PPO learner's cost for the same budget), split as evenly as possible over the workers. With more
than one worker the interleaving of updates, and so the result, depends on the OS scheduler: only
``a3c_workers=1`` is bit-reproducible for a seed.
"""
