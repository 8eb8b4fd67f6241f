// SemanticKITTI label ids as the simulator writes them: one uint32 per point, semantic id in the
// low 16 bits, instance id in the high 16 bits (Behley et al., ICCV 2019). Only vehicles carry an
// instance id; moving vehicles get the ground-truth-only "moving" ids 252/258/259.
#pragma once

#include <cstdint>

namespace sage_icp::sim::label {

enum : std::uint16_t {
    kUnlabeled = 0,
    kCar = 10,
    kTruck = 18,
    kOtherVehicle = 20,
    kRoad = 40,
    kParking = 44,
    kSidewalk = 48,
    kOtherGround = 49,
    kBuilding = 50,
    kFence = 51,
    kOtherStructure = 52,
    kLaneMarking = 60,
    kVegetation = 70,
    kTrunk = 71,
    kTerrain = 72,
    kPole = 80,
    kTrafficSign = 81,
    kOtherObject = 99,
    kMovingCar = 252,
    kMovingTruck = 258,
    kMovingOtherVehicle = 259,
};

inline constexpr std::uint32_t pack(std::uint16_t semantic, std::uint16_t instance) {
    return static_cast<std::uint32_t>(semantic) | (static_cast<std::uint32_t>(instance) << 16);
}
inline constexpr std::uint16_t semantic(std::uint32_t word) {
    return static_cast<std::uint16_t>(word & 0xFFFFu);
}
inline constexpr std::uint16_t instance(std::uint32_t word) {
    return static_cast<std::uint16_t>(word >> 16);
}

inline constexpr bool isVehicle(std::uint16_t id) {
    return id == kCar || id == kTruck || id == kOtherVehicle || id == kMovingCar ||
           id == kMovingTruck || id == kMovingOtherVehicle;
}
inline constexpr bool isMoving(std::uint16_t id) {
    return id >= 252 && id <= 259;
}

/// The moving counterpart of a vehicle class (car -> moving-car, ...); other ids unchanged.
inline constexpr std::uint16_t toMoving(std::uint16_t id) {
    switch (id) {
        case kCar:
            return kMovingCar;
        case kTruck:
            return kMovingTruck;
        case kOtherVehicle:
            return kMovingOtherVehicle;
        default:
            return id;
    }
}

/// What a single-scan segmentation network can output: moving ids collapse to their static class.
inline constexpr std::uint16_t toStatic(std::uint16_t id) {
    switch (id) {
        case kMovingCar:
            return kCar;
        case kMovingTruck:
            return kTruck;
        case kMovingOtherVehicle:
            return kOtherVehicle;
        default:
            return id;
    }
}

/// SemanticKITTI class name, or "unknown".
inline const char *name(std::uint16_t id) {
    switch (id) {
        case kUnlabeled:
            return "unlabeled";
        case kCar:
            return "car";
        case kTruck:
            return "truck";
        case kOtherVehicle:
            return "other-vehicle";
        case kRoad:
            return "road";
        case kParking:
            return "parking";
        case kSidewalk:
            return "sidewalk";
        case kOtherGround:
            return "other-ground";
        case kBuilding:
            return "building";
        case kFence:
            return "fence";
        case kOtherStructure:
            return "other-structure";
        case kLaneMarking:
            return "lane-marking";
        case kVegetation:
            return "vegetation";
        case kTrunk:
            return "trunk";
        case kTerrain:
            return "terrain";
        case kPole:
            return "pole";
        case kTrafficSign:
            return "traffic-sign";
        case kOtherObject:
            return "other-object";
        case kMovingCar:
            return "moving-car";
        case kMovingTruck:
            return "moving-truck";
        case kMovingOtherVehicle:
            return "moving-other-vehicle";
        default:
            return "unknown";
    }
}

/// Every semantic id the simulator emits (the static classes a network would predict).
inline constexpr std::uint16_t kStaticClasses[] = {
    kCar,         kTruck,    kOtherVehicle, kRoad,           kParking,     kSidewalk,
    kOtherGround, kBuilding, kFence,        kOtherStructure, kLaneMarking, kVegetation,
    kTrunk,       kTerrain,  kPole,         kTrafficSign,    kOtherObject};

}  // namespace sage_icp::sim::label
