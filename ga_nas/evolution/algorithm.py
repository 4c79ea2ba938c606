"""The generation loop in ask/tell form, so that the caller owns evaluation and checkpoints::

    ga = GeneticAlgorithm(layout, config.ga, seed=1)
    while not ga.done:
        batch = ga.ask()                                    # the members of the current generation
        ga.tell({key: train_and_score(arch, evaluation_seed(ga.seed, key))
                 for key, arch in batch.pending().items()})
        save(ga.state_dict())                               # JSON; GeneticAlgorithm.from_state resumes

**One generation** (thesis Sec. 4.3.6, Fig. 4.9). Generation 0 is ``population`` random
genomes. Every later generation is, in this order:

1. the ``elitism`` fittest members of the previous generation, copied unchanged (distinct
   networks first; ties go to the earlier member), carrying their fitness;
2. ``population - elitism - immigrants`` offspring: parents drawn by the selection operator,
   paired in draw order, each pair crossed with probability ``crossover.prob``, every child then
   mutated bit by bit (an odd last parent is only mutated); with ``encoding.activation_codes:
   equal``, a field that crossover or mutation would move outside the genome space stays as the
   parent had it (:meth:`~ga_nas.encoding.GenomeLayout.keep_valid`);
3. ``immigrants`` fresh random genomes ("fresh blood").

Fitness belongs to the network, not the bitstring: a member whose canonical key has been
evaluated before in the run gets that fitness from the cache, and :meth:`Batch.pending` lists
each new key once. Fitness values must be finite; larger is better.

**Determinism.** All draws of generation ``g`` come from streams derived from ``(seed, g)``
(:mod:`ga_nas.evolution.seeding`). The state between generations is therefore just data (the
evaluated population, the cache, the history, the hall of fame): the same seed gives the same
run, and a run restored by :meth:`GeneticAlgorithm.from_state` continues exactly as the
uninterrupted one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import deap
import numpy as np

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Architecture, Genome, GenomeLayout
from ga_nas.errors import CheckpointError, ConfigError
from ga_nas.evolution.history import GenerationRecord, HallOfFame, HallOfFameEntry, mean_pairwise_hamming
from ga_nas.evolution.members import Batch, Member, Origin
from ga_nas.evolution.multiobjective import objective_vector
from ga_nas.evolution.operators import Crossover, Mutation, crossover_from_config, mutation_from_config
from ga_nas.evolution.reuse import FitnessReuse, reuse_from
from ga_nas.evolution.seeding import Purpose, breeding_rng, check_seed, evaluation_seed
from ga_nas.evolution.selection import Selection
from ga_nas.evolution.state import STATE_SCHEMA, check_compatible, member_entries, read_saved
from ga_nas.evolution.survival import FitnessSurvival, Survival, survival_from_config
from ga_nas.evolution.termination import Termination, terminations_from_config


class GeneticAlgorithm:
    """The architecture search of thesis Sec. 4.3.6, one generation per ``ask``/``tell``.

    Args:
        layout: the genome layout (search space).
        config: the ``ga`` config section.
        seed: the master seed (integer >= 0); every random draw of the run derives from it.
        selection, crossover, mutation: operators replacing the ones the config names (a
            ``selection`` operator makes the survival :class:`FitnessSurvival` with it).
        survival: the survival strategy replacing the one the config names
            (:mod:`ga_nas.evolution.survival`: tournament, roulette, ranking or NSGA-II).
        reuse: whether a told fitness stays the network's (:mod:`ga_nas.evolution.reuse`);
            replaces ``cache``.
        terminations: extra stopping criteria, checked before the config's (fitness goal,
            stagnation, generation count); the generation count always applies, so a run ends.
        cache: ``True`` (default): a network evaluated before gets that fitness again;
            ``False`` (thesis Sec. 4.3.6: "each network in the population of each generation
            has to be trained"): every member of every generation, elites included, is pending
            in its batch, and :meth:`tell` takes its new fitness (:mod:`ga_nas.evolution.reuse`).
    """

    def __init__(
        self,
        layout: GenomeLayout,
        config: GaConfig,
        seed: int,
        *,
        selection: Selection | None = None,
        crossover: Crossover | None = None,
        mutation: Mutation | None = None,
        terminations: Sequence[Termination] | None = None,
        cache: bool = True,
        survival: Survival | None = None,
        reuse: FitnessReuse | None = None,
    ) -> None:
        self.reuse = reuse if reuse is not None else reuse_from(bool(cache))
        self.layout = layout
        self.config = config
        self.seed = check_seed(seed)
        if survival is None:
            survival = FitnessSurvival(selection) if selection is not None else survival_from_config(config)
        self.survival = survival
        self.crossover = crossover if crossover is not None else crossover_from_config(config.crossover)
        self.mutation = mutation if mutation is not None else mutation_from_config(config.mutation)
        self.terminations: tuple[Termination, ...] = (
            *(terminations or ()),
            *terminations_from_config(config),
        )
        self._next_generation = 0
        self._population: tuple[Member, ...] = ()
        self._history: list[GenerationRecord] = []
        self._hall_of_fame = HallOfFame(config.hall_of_fame)
        self._evaluated: dict[str, float] = {}
        self._accuracy: dict[str, float] = {}  # key -> validation accuracy (an objective)
        self._fidelity: dict[str, float] = {}  # key -> the epochs its fitness was taken at (multi-fidelity)
        self._pool: tuple[Member, ...] = ()  # what the next generation is bred from (the survival's)
        self._stop_reason: str | None = None
        self._batch: Batch | None = None

    # -- the loop -------------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self._stop_reason is not None

    @property
    def stop_reason(self) -> str | None:
        """Why the run ended: ``generations``, ``fitness_goal``, ``stagnation``, or the reason given to :meth:`stop`."""
        return self._stop_reason

    @property
    def generation(self) -> int:
        """The number of the generation :meth:`ask` returns (= generations completed so far)."""
        return self._next_generation

    def ask(self) -> Batch:
        """The members of the current generation; the same batch until :meth:`tell` is called."""
        if self.done:
            raise RuntimeError(f"the run is finished (stop reason: {self._stop_reason}); nothing to ask")
        if self._batch is None:
            self._batch = self._breed(self._next_generation)
        return self._batch

    def tell(
        self, fitnesses: Mapping[str, float], accuracies: Mapping[str, float] | None = None,
        fidelities: Mapping[str, float] | None = None,
    ) -> GenerationRecord:
        """Complete the current generation with the fitness of every pending key.

        ``fitnesses`` must give every key of :attr:`Batch.pending_keys`; it may repeat keys of
        the batch that already carry a fitness, with that same value, and nothing else.
        ``accuracies`` (key -> validation accuracy, the ``accuracy`` objective) is required for
        the pending keys under NSGA-II and kept, if given, otherwise. ``fidelities`` (key -> the
        epochs a multi-fidelity evaluation took its fitness at; a key never given one counts as
        fully trained): survival and parent choice compare the higher fidelity first and the
        fitness (or the objectives) only between equal fidelities.
        """
        batch = self._batch
        if batch is None:
            raise RuntimeError("tell() needs a generation from ask() first")
        in_batch = set(batch.keys)
        given: dict[str, float] = {}
        for key, value in fitnesses.items():
            if key not in in_batch:
                raise ValueError(f"tell(): {key!r} is not a member of generation {batch.generation}")
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"tell(): the fitness of {key!r} must be a number, got {value!r}") from None
            if not math.isfinite(number):
                raise ValueError(f"tell(): the fitness of {key!r} must be finite, got {number!r}")
            self.reuse.check_told(key, number, self._evaluated)
            given[key] = number
        missing = [key for key in batch.pending_keys if key not in given]
        if missing:
            raise ValueError(f"tell(): no fitness for {len(missing)} pending key(s): {missing[:5]}")
        new_accuracy = self._check_accuracies(batch, accuracies)
        self._accuracy.update(new_accuracy)
        self._fidelity.update(self._check_fidelities(batch, fidelities))

        for key in batch.pending_keys:
            self._evaluated[key] = given[key]
        members = tuple(
            m if m.fitness is not None else replace(m, fitness=self._evaluated[m.key]) for m in batch.members
        )
        record = self._summarise(batch.generation, members, n_new_keys=len(batch.pending_keys))
        self._hall_of_fame.update(
            HallOfFameEntry(m.key, m.genome, m.fitness, batch.generation, self.fidelity(m))  # type: ignore[arg-type]
            for m in members
        )
        self._population = members
        self._pool = self.survival.pool(self._pool, members, self.objectives, self.fidelity)
        self._history.append(record)
        self._next_generation += 1
        self._batch = None
        self._stop_reason = self._termination_reason()
        return record

    def stop(self, reason: str = "stopped") -> None:
        """End the run after the last completed generation (a pending batch is dropped)."""
        if not self.done:
            self._stop_reason = str(reason)
        self._batch = None

    # -- results --------------------------------------------------------------------------

    @property
    def population(self) -> tuple[Member, ...]:
        """The last completed generation, with fitnesses."""
        return self._population

    @property
    def history(self) -> tuple[GenerationRecord, ...]:
        return tuple(self._history)

    @property
    def hall_of_fame(self) -> tuple[HallOfFameEntry, ...]:
        return self._hall_of_fame.entries

    @property
    def best(self) -> HallOfFameEntry | None:
        """The fittest network of the run so far at the highest fidelity reached (``None`` before
        the first generation)."""
        return self._hall_of_fame.best

    @property
    def best_architecture(self) -> Architecture | None:
        best = self.best
        return None if best is None else self.layout.decode(best.genome)

    def evaluation_seed(self, key: str) -> int:
        """The seed to train network ``key`` with: :func:`~ga_nas.evolution.evaluation_seed` of this run."""
        return evaluation_seed(self.seed, key)

    @property
    def evaluated(self) -> dict[str, float]:
        """Key -> fitness of every network evaluated in the run (a copy)."""
        return dict(self._evaluated)

    @property
    def accuracies(self) -> dict[str, float]:
        """Key -> validation accuracy of every network told with one (a copy)."""
        return dict(self._accuracy)

    def objectives(self, member: Member) -> tuple[float, ...]:
        """``member``'s objective vector in the order of ``ga.objectives``."""
        return objective_vector(member.architecture, self._accuracy[member.key], self.config.objectives)

    def fidelity(self, member: Member) -> float:
        """The fidelity ``member``'s fitness was taken at (infinity: fully trained, the default)."""
        return self._fidelity.get(member.key, math.inf)

    @property
    def fidelities(self) -> dict[str, float]:
        """Key -> fidelity of every network told with one (a copy; empty without multi-fidelity)."""
        return dict(self._fidelity)

    @property
    def cache(self) -> bool:
        """Whether a network's fitness, once told, stays its fitness (``fitness.cache``)."""
        return self.reuse.cache

    @property
    def parents(self) -> tuple[Member, ...]:
        """The pool the survival keeps across generations (NSGA-II: its survivors, best first);
        ``()`` for a survival that breeds from the last generation."""
        return self.survival.saved_pool(self._pool)

    def _check_accuracies(self, batch: Batch, accuracies: Mapping[str, float] | None) -> dict[str, float]:
        out: dict[str, float] = {}
        for key, value in (accuracies or {}).items():
            if key not in set(batch.keys):
                raise ValueError(f"tell(): {key!r} is not a member of generation {batch.generation}")
            number = float(value)
            if not math.isfinite(number):
                raise ValueError(f"tell(): the accuracy of {key!r} must be finite, got {number!r}")
            out[key] = number
        if self.survival.needs_objectives:
            missing = [k for k in batch.keys if k not in out and k not in self._accuracy]
            if missing:
                raise ValueError(f"tell(): {self.survival.label} needs the accuracy of {len(missing)} key(s): {missing[:5]}")
        return out

    def _check_fidelities(self, batch: Batch, fidelities: Mapping[str, float] | None) -> dict[str, float]:
        out: dict[str, float] = {}
        for key, value in (fidelities or {}).items():
            if key not in set(batch.keys):
                raise ValueError(f"tell(): {key!r} is not a member of generation {batch.generation}")
            number = float(value)
            if math.isnan(number) or number <= 0:
                raise ValueError(f"tell(): the fidelity of {key!r} must be a positive number of epochs, got {value!r}")
            out[key] = number
        return out

    # -- breeding -------------------------------------------------------------------------

    def _breed(self, generation: int) -> Batch:
        cfg = self.config
        new_members_rng = breeding_rng(self.seed, generation, Purpose.NEW_MEMBERS)
        if generation == 0:
            genomes = [self.layout.random(new_members_rng) for _ in range(cfg.population)]
            return Batch(generation, tuple(self._member(g, "initial") for g in genomes))

        pool = self._pool
        elites = self.survival.elites(pool, min(cfg.elitism, len(pool)), self.fidelity)
        n_immigrants = cfg.n_immigrants
        n_offspring = cfg.population - len(elites) - n_immigrants

        selection_rng = breeding_rng(self.seed, generation, Purpose.SELECTION)
        parent_indices = self.survival.parents(pool, n_offspring, selection_rng, self.objectives, self.fidelity)
        parents = [pool[i].genome for i in parent_indices]
        crossover_rng = breeding_rng(self.seed, generation, Purpose.CROSSOVER)
        children: list[Genome] = []
        # keep_valid*: a field the variation would move outside the genome space (equal
        # activation codes) stays as the parent had it; with the thesis's codes they change nothing
        for i in range(0, n_offspring - 1, 2):
            a, b = parents[i], parents[i + 1]
            children.extend(self.layout.keep_valid_pair(a, b, *self.crossover(a, b, crossover_rng)))
        if n_offspring % 2:
            children.append(parents[-1])
        mutation_rng = breeding_rng(self.seed, generation, Purpose.MUTATION)
        children = [self.layout.keep_valid(self.mutation(child, mutation_rng), child) for child in children]
        immigrants = [self.layout.random(new_members_rng) for _ in range(n_immigrants)]

        members = (
            *(replace(m, origin="elite", fitness=self.reuse.elite(m)) for m in elites),
            *(self._member(g, "offspring") for g in children),
            *(self._member(g, "immigrant") for g in immigrants),
        )
        return Batch(generation, members)

    def _member(self, genome: Genome, origin: Origin) -> Member:
        if len(genome) != self.layout.length:
            raise RuntimeError(
                f"an operator produced a genome of {len(genome)} bits, expected {self.layout.length}"
            )
        architecture = self.layout.decode(genome)
        return Member(genome, architecture, origin, self.reuse.carried(architecture.key, self._evaluated))

    def _summarise(self, generation: int, members: tuple[Member, ...], n_new_keys: int) -> GenerationRecord:
        fitness = np.array([m.fitness for m in members], dtype=float)
        best = members[int(np.argmax(fitness))]
        best_so_far = max(
            float(fitness.max()), self._history[-1].best_fitness_so_far if self._history else -math.inf
        )
        n_unique = len({m.key for m in members})
        return GenerationRecord(
            generation=generation,
            max_fitness=float(fitness.max()),
            mean_fitness=float(fitness.mean()),
            min_fitness=float(fitness.min()),
            std_fitness=float(fitness.std()),
            best_key=best.key,
            best_genome=best.genome.to_str(),
            best_fitness_so_far=best_so_far,
            n_members=len(members),
            n_unique_keys=n_unique,
            unique_fraction=n_unique / len(members),
            mean_hamming=mean_pairwise_hamming([m.genome for m in members]),
            n_requested=sum(m.origin != "elite" for m in members),
            n_new_keys=n_new_keys,
            n_elites=sum(m.origin == "elite" for m in members),
            n_immigrants=sum(m.origin == "immigrant" for m in members),
        )

    def _termination_reason(self) -> str | None:
        for criterion in self.terminations:
            reason = criterion.reason(self._history)
            if reason:
                return reason
        return None

    # -- persistence ----------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        """The run after its last completed generation, as JSON-ready data.

        A pending batch (asked, not yet told) is not part of it: it is bred again, identically,
        by the first :meth:`ask` after :meth:`from_state`. The random streams have no state to
        save: they derive from the master seed and the generation number (``rng`` says how).
        """
        return {
            "schema": STATE_SCHEMA,
            "seed": self.seed,
            "next_generation": self._next_generation,
            "stop_reason": self._stop_reason,
            "rng": {
                "master_seed": self.seed,
                "breeding": "numpy SeedSequence(master_seed, spawn_key=(1, generation, purpose))",
                "evaluation": "ga_nas.evolution.seeding.evaluation_seed(master_seed, key)",
            },
            "layout": self.layout.to_dict(),
            "config": self.config.model_dump(mode="json"),
            "population": member_entries(self._population),
            "hall_of_fame": self._hall_of_fame.to_list(),
            "history": [r.to_dict() for r in self._history],
            "evaluated": dict(self._evaluated),
            "cache": self.cache,
            "accuracy": dict(self._accuracy),
            **({"fidelity": dict(self._fidelity)} if self._fidelity else {}),
            "parents": member_entries(self.parents),
            "versions": {"deap": deap.__version__, "numpy": np.__version__},
        }

    @classmethod
    def from_state(
        cls,
        layout: GenomeLayout,
        config: GaConfig,
        state: Mapping[str, Any],
        *,
        allow_config_change: bool = False,
        selection: Selection | None = None,
        crossover: Crossover | None = None,
        mutation: Mutation | None = None,
        terminations: Sequence[Termination] | None = None,
    ) -> GeneticAlgorithm:
        """Resume a run from :meth:`state_dict` (after a JSON round trip, typically).

        ``layout`` must be the one the state was written with. ``config`` may differ from the
        saved one only in ``generations``, ``stop`` and ``hall_of_fame`` unless
        ``allow_config_change`` (the continuation then differs from an uninterrupted run). The
        stop reason is decided afresh from the history and the given config, so a run that
        ended after its generation count can be extended. Raises :class:`CheckpointError`.
        """
        check_compatible(layout, config, state, allow_config_change=allow_config_change)
        try:
            ga = cls(
                layout,
                config,
                state["seed"],
                selection=selection,
                crossover=crossover,
                mutation=mutation,
                terminations=terminations,
                cache=bool(state.get("cache", True)),
            )
            saved = read_saved(layout, config, state)
        except CheckpointError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError, ConfigError) as exc:
            raise CheckpointError(f"GA state: missing or malformed entry: {exc}") from None
        saved.check(needs_pool=ga.survival.needs_objectives)
        ga._next_generation = saved.next_generation
        ga._population = saved.population
        ga._history = saved.history
        ga._evaluated = saved.evaluated
        ga._accuracy = saved.accuracy
        ga._fidelity = {str(k): float(v) for k, v in dict(state.get("fidelity") or {}).items()}
        ga._pool = ga.survival.restored_pool(saved.parents, saved.population)
        ga._hall_of_fame = saved.hall_of_fame
        ga._stop_reason = ga._termination_reason() if saved.history else None
        return ga

    def __repr__(self) -> str:
        state = f"done: {self._stop_reason}" if self.done else f"generation {self._next_generation}"
        return f"GeneticAlgorithm(seed={self.seed}, {state}, {self.layout!r})"

