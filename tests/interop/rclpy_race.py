"""Clients that call at once after discovering the service, many times in a row.

Each round is a new rclpy context (a new DDS participant) whose first act, once
wait_for_service returns, is a call: the node may not have discovered the new reply reader yet,
and must not reply before it has. The calls are answered without planning (a NaN goal, and
list_parameters), which is where the race is tightest.
"""
import math
import time

import rclpy
from rcl_interfaces.srv import ListParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node


def immediate_calls(check, make_request, plan_type, rounds=20, timeout=15.0):
    """`rounds` fresh participants each call /gcs_planner/plan and list_parameters at once."""
    answered, slowest, missing = 0, 0.0, []
    for i in range(rounds):
        ctx = rclpy.Context()
        rclpy.init(context=ctx)
        try:
            node = Node(f"gcs_planner_race_{i}", context=ctx)
            executor = SingleThreadedExecutor(context=ctx)
            executor.add_node(node)
            plan = node.create_client(plan_type, "/gcs_planner/plan")
            params = node.create_client(ListParameters, "/gcs_planner/list_parameters")
            for what, client, req in (("plan", plan, make_request()), ("list_parameters", params,
                                                                        ListParameters.Request())):
                if not client.wait_for_service(timeout_sec=30.0):
                    missing.append(f"{i}:{what}: service not discovered")
                    continue
                t0 = time.time()
                fut = client.call_async(req)
                executor.spin_until_future_complete(fut, timeout_sec=timeout)
                if fut.done() and fut.result() is not None:
                    answered += 1
                    slowest = max(slowest, time.time() - t0)
                else:
                    missing.append(f"{i}:{what}")
            node.destroy_node()
        finally:
            rclpy.shutdown(context=ctx)
    check(f"{2 * rounds} calls at once after discovery, from {rounds} fresh participants, all answered",
          not missing, f"{answered} answered, slowest {slowest:.3f} s; unanswered after {timeout} s: {missing}")


def nan_request(request, start, goal):
    """A request refused at once: a NaN in the goal."""
    bad = list(goal)
    bad[0] = math.nan
    return lambda: request(start, [bad])
