#include "particles.h"

namespace nigori {

void ParticleArrays::Add(const Vec2& pos, ParticleType t, Real density, std::int32_t groupIndex) {
    id.push_back(static_cast<std::int32_t>(x.size()));
    x.push_back(pos);
    u.push_back(Vec2::Zero());
    p.push_back(0);
    rho.push_back(density);
    type.push_back(static_cast<std::uint8_t>(t));
    group.push_back(groupIndex);
    c.push_back(0);
    k.push_back(0);
    eps.push_back(0);
    deposit.push_back(0);
    accel.push_back(Vec2::Zero());
    us.push_back(Vec2::Zero());
    nut.push_back(0);
    shields.push_back(0);
    n.push_back(0);
    surface.push_back(0);
    normal.push_back(Vec2::Zero());
}

std::vector<FieldInfo> ParticleArrays::Fields() {
    return {
        {"position", "m", FieldKind::State, &x},
        {"velocity", "m/s", FieldKind::State, &u},
        {"pressure", "Pa", FieldKind::State, &p},
        {"density", "kg/m^3", FieldKind::State, &rho},
        {"type", "1", FieldKind::State, &type},
        {"id", "1", FieldKind::State, &id},
        {"group", "1", FieldKind::State, &group},
        {"concentration", "1", FieldKind::State, &c},
        {"k", "m^2/s^2", FieldKind::State, &k},
        {"epsilon", "m^2/s^3", FieldKind::State, &eps},
        {"deposit", "m^3/m", FieldKind::State, &deposit},
        {"acceleration_filtered", "m/s^2", FieldKind::State, &accel},
        {"number_density", "1/m^2", FieldKind::Derived, &n},
        {"free_surface", "1", FieldKind::Derived, &surface},
        {"wall_normal", "1", FieldKind::Derived, &normal},
        {"settling_velocity", "m/s", FieldKind::Derived, &us},
        {"nu_t", "m^2/s", FieldKind::Derived, &nut},
        {"shields", "1", FieldKind::Derived, &shields},
    };
}

}  // namespace nigori
